nominal_model: standard PDFF model (no friction)
joints:
  1:I:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.30776662824026646
        stderr: 0.0144570689185537
        unit: N m
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: 0.1799480643049437
        stderr: 0.009127410393585994
        unit: N m
    flags: []
  - effect: viscous_friction
    meaning: 'viscous friction or rotor damping B (same column q''): F_v q'', identified as their sum'
    hyper: {}
    parameters:
      F_v:
        value: 0.11720825964363724
        stderr: 0.006373543271263633
        unit: N m s/rad
    flags: []
  2:II:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.8908011124363738
        stderr: 0.015499964847538055
        unit: N m
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: -0.5831934299811247
        stderr: 0.009959331538068007
        unit: N m
    flags: []
  - effect: viscous_friction
    meaning: 'viscous friction or rotor damping B (same column q''): F_v q'', identified as their sum'
    hyper: {}
    parameters:
      F_v:
        value: 0.22367983753876702
        stderr: 0.008320833383800793
        unit: N m s/rad
    flags: []
  3:III:
  - effect: viscous_friction
    meaning: 'viscous friction or rotor damping B (same column q''): F_v q'', identified as their sum'
    hyper: {}
    parameters:
      F_v:
        value: 0.2516431309519171
        stderr: 0.003824572540678907
        unit: N m s/rad
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: 0.32182043314286185
        stderr: 0.00942376905737481
        unit: N m
    flags: []
  4:IV:
  - effect: viscous_friction
    meaning: 'viscous friction or rotor damping B (same column q''): F_v q'', identified as their sum'
    hyper: {}
    parameters:
      F_v:
        value: 0.32748823209478706
        stderr: 0.005858324604378152
        unit: N m s/rad
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: -0.590545152891719
        stderr: 0.009530727895399329
        unit: N m
    flags: []
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.7055842218704382
        stderr: 0.015693142703068944
        unit: N m
    flags: []
block_effects: []
