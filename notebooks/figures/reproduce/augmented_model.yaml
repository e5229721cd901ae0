format: veloce_pin augmented model 1
nominal_model: standard PDFF model (no friction), + uniform-rod forearm inertia
nominal:
  kind: unspecified
  name: standard PDFF model (no friction), + uniform-rod forearm inertia
signals:
  preset: diagnosis
  window_s: 0.05
  degree: 3
  rest_speed_rad_s: null
joint_names:
- I
- II
- III
- IV
scored_joints:
- 1
- 2
- 3
- 4
joints:
  1:I:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.3021437522023852
        stderr: 0.012924299345985848
        unit: N m
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: 0.18081698156457754
        stderr: 0.008158779358462175
        unit: N m
    flags: []
  - effect: viscous_friction
    meaning: 'viscous friction or rotor damping B (same column q''): F_v q'', identified as their sum'
    hyper: {}
    parameters:
      F_v:
        value: 0.12055669496941734
        stderr: 0.0056975470543476825
        unit: N m s/rad
    flags: []
  2:II:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.8873965301714618
        stderr: 0.014475132493880277
        unit: N m
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: -0.5821408695541198
        stderr: 0.00929818515079125
        unit: N m
    flags: []
  - effect: viscous_friction
    meaning: 'viscous friction or rotor damping B (same column q''): F_v q'', identified as their sum'
    hyper: {}
    parameters:
      F_v:
        value: 0.22741413996747747
        stderr: 0.007769751120140797
        unit: N m s/rad
    flags: []
  3:III:
  - effect: viscous_friction
    meaning: 'viscous friction or rotor damping B (same column q''): F_v q'', identified as their sum'
    hyper: {}
    parameters:
      F_v:
        value: 0.23307206866645208
        stderr: 0.004954601095117312
        unit: N m s/rad
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: 0.31865124985806886
        stderr: 0.007622564494220986
        unit: N m
    flags: []
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.05824122215369054
        stderr: 0.012660784423041327
        unit: N m
    flags: []
  4:IV:
  - effect: viscous_friction
    meaning: 'viscous friction or rotor damping B (same column q''): F_v q'', identified as their sum'
    hyper: {}
    parameters:
      F_v:
        value: 0.32750962599536465
        stderr: 0.00531209599006076
        unit: N m s/rad
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: -0.5867634006305041
        stderr: 0.008643800877106922
        unit: N m
    flags: []
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.7063869341407422
        stderr: 0.01422853072260426
        unit: N m
    flags: []
block_effects: []
