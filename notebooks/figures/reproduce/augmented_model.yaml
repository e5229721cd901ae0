nominal_model: standard PDFF model (no friction), + uniform-rod forearm inertia
joints:
  1:I:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.30210379483689676
        stderr: 0.012932674060455614
        unit: N m
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: 0.18087256019466902
        stderr: 0.008164990033683223
        unit: N m
    flags: []
  - effect: viscous_friction
    meaning: 'viscous friction or rotor damping B (same column q''): F_v q'', identified as their sum'
    hyper: {}
    parameters:
      F_v:
        value: 0.1205457974865576
        stderr: 0.00570149856805889
        unit: N m s/rad
    flags: []
  2:II:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.8889010205160554
        stderr: 0.01431465911058975
        unit: N m
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: -0.582061496163569
        stderr: 0.00919772640383978
        unit: N m
    flags: []
  - effect: viscous_friction
    meaning: 'viscous friction or rotor damping B (same column q''): F_v q'', identified as their sum'
    hyper: {}
    parameters:
      F_v:
        value: 0.22719762915803798
        stderr: 0.007684526679687424
        unit: N m s/rad
    flags: []
  3:III:
  - effect: viscous_friction
    meaning: 'viscous friction or rotor damping B (same column q''): F_v q'', identified as their sum'
    hyper: {}
    parameters:
      F_v:
        value: 0.23310560607252875
        stderr: 0.004947006580161329
        unit: N m s/rad
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: 0.3187539769417984
        stderr: 0.00761156540219512
        unit: N m
    flags: []
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.0576533648347973
        stderr: 0.012640974286291476
        unit: N m
    flags: []
  4:IV:
  - effect: viscous_friction
    meaning: 'viscous friction or rotor damping B (same column q''): F_v q'', identified as their sum'
    hyper: {}
    parameters:
      F_v:
        value: 0.32778904861844455
        stderr: 0.005349287301092789
        unit: N m s/rad
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: -0.5870721052007102
        stderr: 0.008702590782171608
        unit: N m
    flags: []
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.7080487229105838
        stderr: 0.014329545500607237
        unit: N m
    flags: []
block_effects: []
