format: veloce_pin augmented model 1
nominal_model: panda
nominal:
  kind: urdf
  urdf: /root/.pyenv/versions/3.11.7/lib/python3.11/site-packages/cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf
  sha256: 63792d2679f22c4e41cda2c4d9d903644e628970ad0656b9eec8485113941555
  lock:
  - panda_finger_joint1
  - panda_finger_joint2
signals:
  preset: diagnosis
  window_s: 0.05
  degree: 3
  rest_speed_rad_s: null
joint_names:
- panda_joint1
- panda_joint2
- panda_joint3
- panda_joint4
- panda_joint5
- panda_joint6
- panda_joint7
scored_joints:
- 1
- 2
- 3
- 4
- 5
- 6
- 7
joints:
  1:panda_joint1:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.29206192640905654
        stderr: 0.025471525555045785
        unit: N m
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: -0.17011141515189182
        stderr: 0.02370593194204292
        unit: N m
    flags: []
  2:panda_joint2:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.25323565842862555
        stderr: 0.033431879416268705
        unit: N m
    flags: []
  3:panda_joint3:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.2343624887753953
        stderr: 0.0262011539172305
        unit: N m
    flags: []
  4:panda_joint4:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.5709329529958552
        stderr: 0.026582508723210035
        unit: N m
    flags: []
  5:panda_joint5:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.2867125551905958
        stderr: 0.009042416831046137
        unit: N m
    flags: []
  - effect: viscous_friction
    meaning: 'viscous friction F_v dq (same column as rotor/actuator damping: identified together)'
    hyper: {}
    parameters:
      F_v:
        value: 0.05582257806714217
        stderr: 0.012198761080336904
        unit: N m s/rad
    flags: []
  - effect: torque_gain
    meaning: torque constant / gear-ratio error, residual proportional to the nominal model torque
    hyper: {}
    parameters:
      g:
        value: -0.060363673099471174
        stderr: 0.007662428732688009
        unit: '1'
    flags: []
  - effect: position_ripple
    meaning: position ripple of period 2.094 rad (cogging / transmission)
    hyper:
      period_rad: 2.0943951023931953
    parameters:
      a_sin:
        value: 0.047643857389033165
        stderr: 0.008425488716585255
        unit: N m
      b_cos:
        value: -0.0008052082049623523
        stderr: 0.007400938421429454
        unit: N m
    flags: []
  6:panda_joint6:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.1555287536300805
        stderr: 0.00291989523350307
        unit: N m
    flags: []
  - effect: position_spring
    meaning: spring torque proportional to the joint position, k q (cable harness, compensation spring)
    hyper: {}
    parameters:
      k:
        value: 0.0407415688763039
        stderr: 0.0014712449690306327
        unit: N m/rad
    flags: []
  7:panda_joint7:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.2380499851360763
        stderr: 0.005409844544815756
        unit: N m
    flags: []
  - effect: viscous_friction
    meaning: 'viscous friction F_v dq (same column as rotor/actuator damping: identified together)'
    hyper: {}
    parameters:
      F_v:
        value: 0.03847667201990973
        stderr: 0.0061492729514609976
        unit: N m s/rad
    flags: []
  - effect: position_ripple
    meaning: position ripple of period 1.571 rad (cogging / transmission)
    hyper:
      period_rad: 1.5707963267948966
    parameters:
      a_sin:
        value: 0.00793811908657548
        stderr: 0.00429638555282046
        unit: N m
      b_cos:
        value: 0.024816460837839876
        stderr: 0.004107055992363385
        unit: N m
    flags: []
block_effects:
- effect: rigid_body_parameters
  meaning: errors in the link inertial parameters (masses, centres of mass, inertias) of the URDF, identified as 43 base-parameter
    corrections delta_beta
  hyper: {}
  flags: []
  base_parameters:
  - name: beta01:I_zz[panda_joint1]
    expression: I_zz[panda_joint1] + 1 I_yy[panda_joint2]
    urdf: 0.03733744848940618
    delta: -0.00776173531936111
    stderr: 0.02491435594340463
    identified: 0.02957571317004507
    unit: kg m^2
  - name: beta02:mc_x[panda_joint2]
    expression: mc_x[panda_joint2]
    urdf: -0.002031994566
    delta: 0.029184035966297147
    stderr: 0.005657590741592496
    identified: 0.027152041400297148
    unit: kg m
  - name: beta03:I_xy[panda_joint2]
    expression: I_xy[panda_joint2]
    urdf: -0.00398335888393552
    delta: 3.199883257050809e-07
    stderr: 0.02446332429958827
    identified: -0.003983038895609814
    unit: kg m^2
  - name: beta04:I_xz[panda_joint2]
    expression: I_xz[panda_joint2]
    urdf: 0.01026110182100817
    delta: -9.136056436360784e-05
    stderr: 0.029453816540997817
    identified: 0.010169741256644561
    unit: kg m^2
  - name: beta05:I_yz[panda_joint2]
    expression: I_yz[panda_joint2]
    urdf: 0.0007689361029464
    delta: -0.00015870730849179492
    stderr: 0.01958742574841396
    identified: 0.0006102287944546051
    unit: kg m^2
  - name: beta06:I_zz[panda_joint2]
    expression: I_zz[panda_joint2] + 1 I_yy[panda_joint2] - 1 I_xx[panda_joint2]
    urdf: 0.046155764989863596
    delta: -0.0002736862650353132
    stderr: 0.06482149922092029
    identified: 0.04588207872482828
    unit: kg m^2
  - name: beta07:mc_x[panda_joint3]
    expression: mc_x[panda_joint3] + 0.0825 m[panda_joint7] + 0.0825 m[panda_joint5] + 0.0825 m[panda_joint6] + 0.0825 m[panda_joint4]
    urdf: 0.7468579598719998
    delta: -0.018101471772449806
    stderr: 0.00674996588409261
    identified: 0.72875648809955
    unit: kg m
  - name: beta08:mc_z[panda_joint3]
    expression: mc_z[panda_joint3] - 1 mc_y[panda_joint2] + 0.316 m[panda_joint7] + 0.316 m[panda_joint5] + 0.316 m[panda_joint6]
      + 0.316 m[panda_joint4] + 0.316 m[panda_joint3]
    urdf: 3.344500043512002
    delta: -0.21581697483328338
    stderr: 0.011293221715952845
    identified: 3.128683068678719
    unit: kg m
  - name: beta09:I_xy[panda_joint3]
    expression: I_xy[panda_joint3] + 0.0825 mc_y[panda_joint3]
    urdf: 0.002206822906484258
    delta: 0.00032421040026883215
    stderr: 0.02003312804700355
    identified: 0.00253103330675309
    unit: kg m^2
  - name: beta10:I_yy[panda_joint3]
    expression: I_yy[panda_joint3] - 1 I_yy[panda_joint2] + 0.632 mc_y[panda_joint2] - 0.0930497 m[panda_joint7] - 0.0930497
      m[panda_joint5] + 1 I_xx[panda_joint2] - 0.0930497 m[panda_joint6] - 0.0930497 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.0430374277361067
    delta: 0.002886619352039252
    stderr: 0.0603391381016846
    identified: -1.0401508083840676
    unit: kg m^2
  - name: beta11:I_xz[panda_joint3]
    expression: I_xz[panda_joint3]
    urdf: -0.005487648106562255
    delta: 0.004356047505527492
    stderr: 0.015368527417388757
    identified: -0.0011316006010347627
    unit: kg m^2
  - name: beta12:I_yz[panda_joint3]
    expression: I_yz[panda_joint3]
    urdf: -0.0043772571218395825
    delta: 0.007652625009814621
    stderr: 0.016603043635676412
    identified: 0.0032753678879750385
    unit: kg m^2
  - name: beta13:I_zz[panda_joint3]
    expression: I_zz[panda_joint3] + 1 I_yy[panda_joint2] - 0.632 mc_y[panda_joint2] - 1 I_xx[panda_joint3] + 0.106662 m[panda_joint7]
      + 0.106662 m[panda_joint5] - 1 I_xx[panda_joint2] + 0.106662 m[panda_joint6] + 0.106662 m[panda_joint4] + 0.099856 m[panda_joint3]
    urdf: 1.1662422697891626
    delta: -0.003510802612281937
    stderr: 0.06120450326766843
    identified: 1.1627314671768807
    unit: kg m^2
  - name: beta14:mc_x[panda_joint4]
    expression: mc_x[panda_joint4] - 0.0825 m[panda_joint7] - 0.0825 m[panda_joint5] - 0.0825 m[panda_joint6]
    urdf: -0.5527802746499995
    delta: 0.07945186052238175
    stderr: 0.0058953189515153605
    identified: -0.4733284141276177
    unit: kg m
  - name: beta15:mc_z[panda_joint4]
    expression: mc_z[panda_joint4] - 1 mc_y[panda_joint3]
    urdf: -0.028227094878000028
    delta: 0.03019468460611759
    stderr: 0.006229017072181796
    identified: 0.0019675897281175615
    unit: kg m
  - name: beta16:I_xy[panda_joint4]
    expression: I_xy[panda_joint4] - 0.0825 mc_y[panda_joint4]
    urdf: -0.003192320486786738
    delta: -0.005452803302489847
    stderr: 0.007279623573459922
    identified: -0.008645123789276586
    unit: kg m^2
  - name: beta17:I_yy[panda_joint4]
    expression: I_yy[panda_joint4] - 1 I_yy[panda_joint2] + 0.632 mc_y[panda_joint2] + 1 I_xx[panda_joint3] - 0.0930498 m[panda_joint7]
      - 0.0930497 m[panda_joint5] + 1 I_xx[panda_joint2] - 0.0930497 m[panda_joint6] - 0.099856 m[panda_joint4] - 0.099856
      m[panda_joint3]
    urdf: -1.0314415636409413
    delta: -0.013017915605669315
    stderr: 0.061416755231475044
    identified: -1.0444594792466106
    unit: kg m^2
  - name: beta18:I_xz[panda_joint4]
    expression: I_xz[panda_joint4]
    urdf: 0.003905355026276097
    delta: -0.0031418904659013982
    stderr: 0.010389414127409275
    identified: 0.0007634645603746986
    unit: kg m^2
  - name: beta19:I_yz[panda_joint4]
    expression: I_yz[panda_joint4]
    urdf: -0.0016444875773692635
    delta: -0.005816430090088603
    stderr: 0.01062467506398984
    identified: -0.007460917667457867
    unit: kg m^2
  - name: beta20:I_zz[panda_joint4]
    expression: I_zz[panda_joint4] + 1 I_yy[panda_joint2] - 1 I_xx[panda_joint4] - 0.632 mc_y[panda_joint2] - 1 I_xx[panda_joint3]
      + 0.106662 m[panda_joint7] + 0.106662 m[panda_joint5] - 1 I_xx[panda_joint2] + 0.106662 m[panda_joint6] + 0.099856 m[panda_joint4]
      + 0.099856 m[panda_joint3]
    urdf: 1.133481835954572
    delta: -0.020626188390917136
    stderr: 0.06469673320546133
    identified: 1.1128556475636548
    unit: kg m^2
  - name: beta21:mc_x[panda_joint5]
    expression: mc_x[panda_joint5]
    urdf: -0.014653732538
    delta: 0.018461332918081264
    stderr: 0.0011030940775460486
    identified: 0.0038076003800812646
    unit: kg m
  - name: beta22:mc_z[panda_joint5]
    expression: mc_z[panda_joint5] + 1 mc_y[panda_joint4] + 0.384 m[panda_joint7] + 0.384 m[panda_joint5] + 0.384 m[panda_joint6]
    urdf: 2.012523553603
    delta: -0.29811663508510283
    stderr: 0.002864496556530131
    identified: 1.7144069185178974
    unit: kg m
  - name: beta23:I_xy[panda_joint5]
    expression: I_xy[panda_joint5]
    urdf: -0.0015152444733270301
    delta: 0.0019530860980626842
    stderr: 0.002801171639353369
    identified: 0.00043784162473565406
    unit: kg m^2
  - name: beta24:I_yy[panda_joint5]
    expression: I_yy[panda_joint5] - 1 I_yy[panda_joint2] - 0.768 mc_y[panda_joint4] + 1 I_xx[panda_joint4] + 0.632 mc_y[panda_joint2]
      + 1 I_xx[panda_joint3] - 0.247312 m[panda_joint7] - 0.247312 m[panda_joint5] + 1 I_xx[panda_joint2] - 0.247312 m[panda_joint6]
      - 0.099856 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.929336557868861
    delta: 0.07878371580578643
    stderr: 0.06257189366622183
    identified: -1.8505528420630746
    unit: kg m^2
  - name: beta25:I_xz[panda_joint5]
    expression: I_xz[panda_joint5]
    urdf: -0.004600245517563105
    delta: 0.0037751036184377725
    stderr: 0.0023896507810887897
    identified: -0.0008251418991253329
    unit: kg m^2
  - name: beta26:I_yz[panda_joint5]
    expression: I_yz[panda_joint5]
    urdf: 0.0021640520520981297
    delta: 0.0061071444470038715
    stderr: 0.003290091696806584
    identified: 0.008271196499102
    unit: kg m^2
  - name: beta27:I_zz[panda_joint5]
    expression: I_zz[panda_joint5] + 1 I_yy[panda_joint2] + 0.768 mc_y[panda_joint4] - 1 I_xx[panda_joint5] - 1 I_xx[panda_joint4]
      - 0.632 mc_y[panda_joint2] - 1 I_xx[panda_joint3] + 0.247312 m[panda_joint7] + 0.247312 m[panda_joint5] - 1 I_xx[panda_joint2]
      + 0.247312 m[panda_joint6] + 0.099856 m[panda_joint4] + 0.099856 m[panda_joint3]
    urdf: 1.9322388699989155
    delta: -0.07912249472400837
    stderr: 0.06289958367125277
    identified: 1.8531163752749071
    unit: kg m^2
  - name: beta28:mc_x[panda_joint6]
    expression: mc_x[panda_joint6] + 0.088 m[panda_joint7]
    urdf: 0.23184755269499996
    delta: -0.055562002179346294
    stderr: 0.0007018705375472225
    identified: 0.17628555051565367
    unit: kg m
  - name: beta29:mc_z[panda_joint6]
    expression: mc_z[panda_joint6] - 1 mc_y[panda_joint5]
    urdf: -0.067870631425
    delta: -0.020103315761782186
    stderr: 0.000887622191375104
    identified: -0.08797394718678218
    unit: kg m
  - name: beta30:I_xx[panda_joint6]
    expression: I_xx[panda_joint6] - 1 I_yy[panda_joint2] - 1 I_zz[panda_joint6] - 0.768 mc_y[panda_joint4] + 1 I_xx[panda_joint5]
      + 1 I_xx[panda_joint4] + 0.632 mc_y[panda_joint2] + 1 I_xx[panda_joint3] - 0.255056 m[panda_joint7] - 0.247312 m[panda_joint5]
      + 1 I_xx[panda_joint2] - 0.247312 m[panda_joint6] - 0.099856 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.942264781476155
    delta: 0.08783863325843073
    stderr: 0.06299806532697637
    identified: -1.8544261482177242
    unit: kg m^2
  - name: beta31:I_xy[panda_joint6]
    expression: I_xy[panda_joint6] + 0.088 mc_y[panda_joint6]
    urdf: -0.0005462437073966834
    delta: 0.0004063169733040645
    stderr: 0.0013230940977882826
    identified: -0.0001399267340926189
    unit: kg m^2
  - name: beta32:I_yy[panda_joint6]
    expression: I_yy[panda_joint6] - 1 I_yy[panda_joint2] - 0.768 mc_y[panda_joint4] + 1 I_xx[panda_joint5] + 1 I_xx[panda_joint4]
      + 0.632 mc_y[panda_joint2] + 1 I_xx[panda_joint3] - 0.239568 m[panda_joint7] - 0.247312 m[panda_joint5] + 1 I_xx[panda_joint2]
      - 0.247312 m[panda_joint6] - 0.099856 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.8992202707349797
    delta: 0.0697060932292976
    stderr: 0.06302332794696439
    identified: -1.829514177505682
    unit: kg m^2
  - name: beta33:I_xz[panda_joint6]
    expression: I_xz[panda_joint6]
    urdf: -0.00010375891721868492
    delta: 0.00010936527168071126
    stderr: 0.00137666955663038
    identified: 5.606354462026341e-06
    unit: kg m^2
  - name: beta34:I_yz[panda_joint6]
    expression: I_yz[panda_joint6]
    urdf: 9.3569097314605e-05
    delta: 0.003583651993931671
    stderr: 0.0015199729289561308
    identified: 0.003677221091246276
    unit: kg m^2
  - name: beta35:mc_x[panda_joint7]
    expression: mc_x[panda_joint7]
    urdf: 0.0025736053713382055
    delta: -0.0026653006570749056
    stderr: 0.0005256507509724055
    identified: -9.169528573670007e-05
    unit: kg m
  - name: beta36:mc_y[panda_joint7]
    expression: mc_y[panda_joint7]
    urdf: 0.002034439958661797
    delta: -0.0012785910080930344
    stderr: 0.00043869171117818503
    identified: 0.0007558489505687625
    unit: kg m
  - name: beta37:mc_z[panda_joint7]
    expression: mc_z[panda_joint7] - 1 mc_y[panda_joint6]
    urdf: 0.17380470556900002
    delta: -0.10848830653068037
    stderr: 0.0005280461895021953
    identified: 0.06531639903831965
    unit: kg m
  - name: beta38:I_xx[panda_joint7]
    expression: I_xx[panda_joint7] + 1 I_zz[panda_joint6] + 0.007744 m[panda_joint7]
    urdf: 0.05500922578918857
    delta: -0.035489380841491294
    stderr: 0.002025917362066983
    identified: 0.019519844947697276
    unit: kg m^2
  - name: beta39:I_xy[panda_joint7]
    expression: I_xy[panda_joint7]
    urdf: 0.0003913912816842479
    delta: -0.0011817736101290912
    stderr: 0.0009444918641466252
    identified: -0.0007903823284448433
    unit: kg m^2
  - name: beta40:I_yy[panda_joint7]
    expression: I_yy[panda_joint7] + 1 I_zz[panda_joint6] + 0.007744 m[panda_joint7]
    urdf: 0.05258828201066745
    delta: -0.03254734110821845
    stderr: 0.0018325934015880959
    identified: 0.020040940902449005
    unit: kg m^2
  - name: beta41:I_xz[panda_joint7]
    expression: I_xz[panda_joint7]
    urdf: -0.000965305169919112
    delta: -0.0005834880372265546
    stderr: 0.0010589644119423987
    identified: -0.0015487932071456666
    unit: kg m^2
  - name: beta42:I_yz[panda_joint7]
    expression: I_yz[panda_joint7]
    urdf: -0.0012555365982728983
    delta: 9.908601070144938e-05
    stderr: 0.001185857521895993
    identified: -0.0011564505875714488
    unit: kg m^2
  - name: beta43:I_zz[panda_joint7]
    expression: I_zz[panda_joint7]
    urdf: 0.006684151967360946
    delta: -0.005017881031106112
    stderr: 0.0013350815011805848
    identified: 0.0016662709362548342
    unit: kg m^2
  standard_parameters:
    m[panda_joint1]: 4.970699523692737
    mc_x[panda_joint1]: 0.019258327897460147
    mc_y[panda_joint1]: 0.009990035781331022
    mc_z[panda_joint1]: -0.23671356779410124
    I_xx[panda_joint1]: 0.7158515098731276
    I_xy[panda_joint1]: -0.00021267601741592753
    I_yy[panda_joint1]: 0.7167700910838596
    I_xz[panda_joint1]: 0.00768830026238204
    I_yz[panda_joint1]: 0.019532657709360916
    I_zz[panda_joint1]: 0.001990711144369878
    m[panda_joint2]: 4.320701948469702
    mc_x[panda_joint2]: 0.027152041400297148
    mc_y[panda_joint2]: -0.2006740544589317
    mc_z[panda_joint2]: -0.03616257971819146
    I_xx[panda_joint2]: 0.015171962836960193
    I_xy[panda_joint2]: -0.003983038895609814
    I_yy[panda_joint2]: 0.02758500202567519
    I_xz[panda_joint2]: 0.010169741256644561
    I_yz[panda_joint2]: 0.0006102287944546051
    I_zz[panda_joint2]: 0.0334690395361133
    m[panda_joint3]: 2.565478379585057
    mc_x[panda_joint3]: 0.030201650451759314
    mc_y[panda_joint3]: -0.04983637061500587
    mc_z[panda_joint3]: -0.5583588652042678
    I_xx[panda_joint3]: 0.1515578745636701
    I_xy[panda_joint3]: 0.006642533882491074
    I_yy[panda_joint3]: 0.1431497090147495
    I_xz[panda_joint3]: -0.0011316006010347627
    I_yz[panda_joint3]: 0.0032753678879750376
    I_zz[panda_joint3]: 0.015727276129847777
    m[panda_joint4]: 3.8771780904373743
    mc_x[panda_joint4]: -0.09464076894091089
    mc_y[panda_joint4]: 0.2020655259495139
    mc_z[panda_joint4]: -0.047868780886888326
    I_xx[panda_joint4]: 0.036166089998630246
    I_xy[panda_joint4]: 0.00802528210155836
    I_yy[panda_joint4]: 0.013672206966576117
    I_xz[panda_joint4]: 0.0007634645603746986
    I_yz[panda_joint4]: -0.007460917667457868
    I_zz[panda_joint4]: 0.028406589893291825
    m[panda_joint5]: 1.9542668416759672
    mc_x[panda_joint5]: 0.003807600380081261
    mc_y[panda_joint5]: 0.06012067232164937
    mc_z[panda_joint5]: -0.2502774650279279
    I_xx[panda_joint5]: 0.035495916360894046
    I_xy[panda_joint5]: 0.00043784162473565385
    I_yy[panda_joint5]: 0.03468645012559424
    I_xz[panda_joint5]: -0.0008251418991253329
    I_yz[panda_joint5]: 0.008271196499102003
    I_zz[panda_joint5]: 0.0033729994471313916
    m[panda_joint6]: 2.1512374936631335
    mc_x[panda_joint6]: 0.13363644382633993
    mc_y[panda_joint6]: -0.04353441169492274
    mc_z[panda_joint6]: -0.02785327486513282
    I_xx[panda_joint6]: 0.01108051034796127
    I_xy[panda_joint6]: 0.0036911014950605794
    I_yy[panda_joint6]: 0.01647607693343385
    I_xz[panda_joint6]: 5.606354462026341e-06
    I_yz[panda_joint6]: 0.0036772210912462758
    I_zz[panda_joint6]: 0.012010161349250327
    m[panda_joint7]: 0.4846489396512925
    mc_x[panda_joint7]: -9.169528573669964e-05
    mc_y[panda_joint7]: 0.0007558489505687625
    mc_z[panda_joint7]: 0.021781987343396925
    I_xx[panda_joint7]: 0.0037565622097873244
    I_xy[panda_joint7]: -0.0007903823284448433
    I_yy[panda_joint7]: 0.004277658164539018
    I_xz[panda_joint7]: -0.0015487932071456666
    I_yz[panda_joint7]: -0.0011564505875714488
    I_zz[panda_joint7]: 0.0016662709362548342
  joints:
  - 1
  - 2
  - 3
  - 4
  - 5
  - 6
  - 7
physical:
  active_constraints:
  - effect: rigid_body_parameters
    joint: 1
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint1; without the constraint: smallest eigenvalue -0.00129)'
  - effect: rigid_body_parameters
    joint: 2
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint2; without the constraint: smallest eigenvalue -0.00104)'
  - effect: rigid_body_parameters
    joint: 3
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint3; without the constraint: smallest eigenvalue -0.0139)'
  - effect: rigid_body_parameters
    joint: 4
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint4; without the constraint: smallest eigenvalue -0.0166)'
  - effect: rigid_body_parameters
    joint: 5
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint5; without the constraint: smallest eigenvalue 0.00169)'
  - effect: rigid_body_parameters
    joint: 6
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint6; without the constraint: smallest eigenvalue -0.0145)'
  - effect: rigid_body_parameters
    joint: 7
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint7; without the constraint: smallest eigenvalue -0.00401)'
  lambda: 0.01
  validation: leave-region-out on the fit part (4 configuration-space regions, 0.05 s guard)
