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
  - effect: viscous_friction
    meaning: 'viscous friction F_v dq (same column as rotor/actuator damping: identified together)'
    hyper: {}
    parameters:
      F_v:
        value: -0.018657116796078895
        stderr: 0.06479428858592969
        unit: N m s/rad
    flags:
    - 'viscous_friction on joint 1: F_v = -0.01866 N m s/rad < 0 is non-physical (within 2 standard errors of 0)'
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: -0.1735077312794675
        stderr: 0.023813650044780598
        unit: N m
    flags: []
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.3062365087131943
        stderr: 0.04896349968145692
        unit: N m
    flags: []
  2:panda_joint2:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.3036521839746312
        stderr: 0.034415644738153464
        unit: N m
    flags: []
  3:panda_joint3:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.2106963523342821
        stderr: 0.026567976339344046
        unit: N m
    flags: []
  4:panda_joint4:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.5791976506366734
        stderr: 0.026916950678619444
        unit: N m
    flags: []
  5:panda_joint5:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.2978505810217447
        stderr: 0.005715508074213946
        unit: N m
    flags: []
  - effect: position_ripple
    meaning: position ripple of period 3.142 rad (cogging / transmission)
    hyper:
      period_rad: 3.141592653589793
    parameters:
      a_sin:
        value: 0.06598559466390878
        stderr: 0.01498004029416155
        unit: N m
      b_cos:
        value: -0.07607267277000344
        stderr: 0.010319061392131009
        unit: N m
    flags: []
  - effect: torque_gain
    meaning: torque constant / gear-ratio error, residual proportional to the nominal model torque
    hyper: {}
    parameters:
      g:
        value: -0.05473736523913919
        stderr: 0.008132840171802139
        unit: '1'
    flags: []
  6:panda_joint6:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.14932024941274408
        stderr: 0.0030456663305951518
        unit: N m
    flags: []
  - effect: position_ripple
    meaning: position ripple of period 6.283 rad (cogging / transmission)
    hyper:
      period_rad: 6.283185307179586
    parameters:
      a_sin:
        value: 0.06563415091185201
        stderr: 0.004240027862241598
        unit: N m
      b_cos:
        value: -0.07849616737126172
        stderr: 0.005618806237229575
        unit: N m
    flags: []
  7:panda_joint7:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.27855730775589865
        stderr: 0.0028368456284397696
        unit: N m
    flags: []
  - effect: stribeck_friction
    meaning: Stribeck (static friction excess) F_s exp(-(dq/0.2 rad/s)^2) sign(dq)
    hyper:
      vs_rad_s: 0.2
    parameters:
      F_s:
        value: -0.09728785913045217
        stderr: 0.009899612739356686
        unit: N m
    flags:
    - 'stribeck_friction on joint 7: F_s = -0.09729 N m < 0 is non-physical (significant)'
    eps_rad_s: 0.02
  - effect: position_ripple
    meaning: position ripple of period 1.571 rad (cogging / transmission)
    hyper:
      period_rad: 1.5707963267948966
    parameters:
      a_sin:
        value: 0.007413217720700298
        stderr: 0.0039620164639325535
        unit: N m
      b_cos:
        value: 0.02267278386532486
        stderr: 0.0037537024318924734
        unit: N m
    flags: []
block_effects:
- effect: rigid_body_parameters
  meaning: errors in the link inertial parameters (masses, centres of mass, inertias) of the URDF, identified as 43 base-parameter
    corrections delta_beta
  hyper: {}
  flags:
  - 'rigid_body_parameters: beta01:I_zz[panda_joint1] = -0.02721 kg m^2 (URDF 0.03734 + delta -0.06454 +- 0.025) <= 0, but
    it is a positive combination of masses / diagonal inertias: I_zz[panda_joint1] + 1 I_yy[panda_joint2]'
  - 'rigid_body_parameters: beta43:I_zz[panda_joint7] = -0.001726 kg m^2 (URDF 0.006684 + delta -0.00841 +- 0.0012) <= 0,
    but it is a positive combination of masses / diagonal inertias: I_zz[panda_joint7]'
  base_parameters:
  - name: beta01:I_zz[panda_joint1]
    expression: I_zz[panda_joint1] + 1 I_yy[panda_joint2]
    urdf: 0.03733744848940618
    delta: -0.06454424586362136
    stderr: 0.025088493185702325
    identified: -0.027206797374215178
    unit: kg m^2
  - name: beta02:mc_x[panda_joint2]
    expression: mc_x[panda_joint2]
    urdf: -0.002031994566
    delta: 0.04011564733207125
    stderr: 0.005753921451851189
    identified: 0.03808365276607125
    unit: kg m
  - name: beta03:I_xy[panda_joint2]
    expression: I_xy[panda_joint2]
    urdf: -0.00398335888393552
    delta: -0.04780275693301477
    stderr: 0.025083220727695334
    identified: -0.05178611581695029
    unit: kg m^2
  - name: beta04:I_xz[panda_joint2]
    expression: I_xz[panda_joint2]
    urdf: 0.01026110182100817
    delta: -0.1026929739178866
    stderr: 0.0296845951788606
    identified: -0.09243187209687843
    unit: kg m^2
  - name: beta05:I_yz[panda_joint2]
    expression: I_yz[panda_joint2]
    urdf: 0.0007689361029464
    delta: -0.0012765426730229914
    stderr: 0.020262246790359616
    identified: -0.0005076065700765914
    unit: kg m^2
  - name: beta06:I_zz[panda_joint2]
    expression: I_zz[panda_joint2] + 1 I_yy[panda_joint2] - 1 I_xx[panda_joint2]
    urdf: 0.046155764989863596
    delta: -0.07306418549717508
    stderr: 0.06589345301638108
    identified: -0.026908420507311487
    unit: kg m^2
  - name: beta07:mc_x[panda_joint3]
    expression: mc_x[panda_joint3] + 0.0825 m[panda_joint7] + 0.0825 m[panda_joint5] + 0.0825 m[panda_joint6] + 0.0825 m[panda_joint4]
    urdf: 0.7468579598719999
    delta: -0.015581327575609906
    stderr: 0.006853778205280295
    identified: 0.73127663229639
    unit: kg m
  - name: beta08:mc_z[panda_joint3]
    expression: mc_z[panda_joint3] - 1 mc_y[panda_joint2] + 0.316 m[panda_joint7] + 0.316 m[panda_joint5] + 0.316 m[panda_joint6]
      + 0.316 m[panda_joint4] + 0.316 m[panda_joint3]
    urdf: 3.344500043512002
    delta: -0.1996339507559273
    stderr: 0.011445718962277128
    identified: 3.1448660927560748
    unit: kg m
  - name: beta09:I_xy[panda_joint3]
    expression: I_xy[panda_joint3] + 0.0825 mc_y[panda_joint3]
    urdf: 0.0022068229064842564
    delta: 0.011134961528264903
    stderr: 0.02043478633978383
    identified: 0.01334178443474916
    unit: kg m^2
  - name: beta10:I_yy[panda_joint3]
    expression: I_yy[panda_joint3] - 1 I_yy[panda_joint2] + 0.632 mc_y[panda_joint2] - 0.0930497 m[panda_joint7] - 0.0930497
      m[panda_joint5] + 1 I_xx[panda_joint2] - 0.0930497 m[panda_joint6] - 0.0930497 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.0430374277361067
    delta: -0.08452745847298858
    stderr: 0.061821276323102504
    identified: -1.1275648862090952
    unit: kg m^2
  - name: beta11:I_xz[panda_joint3]
    expression: I_xz[panda_joint3]
    urdf: -0.005487648106562255
    delta: 0.01407829731017852
    stderr: 0.015569809224377252
    identified: 0.008590649203616265
    unit: kg m^2
  - name: beta12:I_yz[panda_joint3]
    expression: I_yz[panda_joint3]
    urdf: -0.0043772571218395825
    delta: 0.011966712499900497
    stderr: 0.0167517510603462
    identified: 0.007589455378060914
    unit: kg m^2
  - name: beta13:I_zz[panda_joint3]
    expression: I_zz[panda_joint3] + 1 I_yy[panda_joint2] - 0.632 mc_y[panda_joint2] - 1 I_xx[panda_joint3] + 0.106662 m[panda_joint7]
      + 0.106662 m[panda_joint5] - 1 I_xx[panda_joint2] + 0.106662 m[panda_joint6] + 0.106662 m[panda_joint4] + 0.099856 m[panda_joint3]
    urdf: 1.1662422697891621
    delta: 0.06352216528839941
    stderr: 0.06234427916463244
    identified: 1.2297644350775616
    unit: kg m^2
  - name: beta14:mc_x[panda_joint4]
    expression: mc_x[panda_joint4] - 0.0825 m[panda_joint7] - 0.0825 m[panda_joint5] - 0.0825 m[panda_joint6]
    urdf: -0.5527802746499992
    delta: 0.05226224832994027
    stderr: 0.006022471536661091
    identified: -0.5005180263200589
    unit: kg m
  - name: beta15:mc_z[panda_joint4]
    expression: mc_z[panda_joint4] - 1 mc_y[panda_joint3]
    urdf: -0.028227094878000028
    delta: 0.045316180585247216
    stderr: 0.006301535729852829
    identified: 0.01708908570724719
    unit: kg m
  - name: beta16:I_xy[panda_joint4]
    expression: I_xy[panda_joint4] - 0.0825 mc_y[panda_joint4]
    urdf: -0.0031923204867867067
    delta: 0.0007480274527519693
    stderr: 0.007323199498731055
    identified: -0.0024442930340347374
    unit: kg m^2
  - name: beta17:I_yy[panda_joint4]
    expression: I_yy[panda_joint4] - 1 I_yy[panda_joint2] + 0.632 mc_y[panda_joint2] + 1 I_xx[panda_joint3] - 0.0930498 m[panda_joint7]
      - 0.0930497 m[panda_joint5] + 1 I_xx[panda_joint2] - 0.0930497 m[panda_joint6] - 0.099856 m[panda_joint4] - 0.099856
      m[panda_joint3]
    urdf: -1.0314415636409409
    delta: -0.1320288424350435
    stderr: 0.06227362554948542
    identified: -1.1634704060759844
    unit: kg m^2
  - name: beta18:I_xz[panda_joint4]
    expression: I_xz[panda_joint4]
    urdf: 0.003905355026276097
    delta: -0.006429463041165783
    stderr: 0.01062281878134656
    identified: -0.0025241080148896864
    unit: kg m^2
  - name: beta19:I_yz[panda_joint4]
    expression: I_yz[panda_joint4]
    urdf: -0.0016444875773692635
    delta: -0.009795373968079056
    stderr: 0.010720509540785439
    identified: -0.01143986154544832
    unit: kg m^2
  - name: beta20:I_zz[panda_joint4]
    expression: I_zz[panda_joint4] + 1 I_yy[panda_joint2] - 1 I_xx[panda_joint4] - 0.632 mc_y[panda_joint2] - 1 I_xx[panda_joint3]
      + 0.106662 m[panda_joint7] + 0.106662 m[panda_joint5] - 1 I_xx[panda_joint2] + 0.106662 m[panda_joint6] + 0.099856 m[panda_joint4]
      + 0.099856 m[panda_joint3]
    urdf: 1.1334818359545717
    delta: -0.05996280878224179
    stderr: 0.06602892534975381
    identified: 1.07351902717233
    unit: kg m^2
  - name: beta21:mc_x[panda_joint5]
    expression: mc_x[panda_joint5]
    urdf: -0.014653732538
    delta: 0.021203048934625553
    stderr: 0.0010308849587784422
    identified: 0.006549316396625553
    unit: kg m
  - name: beta22:mc_y[panda_joint5]
    expression: mc_y[panda_joint5] - 1 mc_z[panda_joint6]
    urdf: 0.067870631425
    delta: 0.031276543271813395
    stderr: 0.0022324546583764125
    identified: 0.09914717469681339
    unit: kg m
  - name: beta23:mc_z[panda_joint5]
    expression: mc_z[panda_joint5] + 1 mc_y[panda_joint4] + 0.384 m[panda_joint7] + 0.384 m[panda_joint5] + 0.384 m[panda_joint6]
    urdf: 2.0125235536029997
    delta: -0.30095197602645646
    stderr: 0.0028925651746836267
    identified: 1.7115715775765432
    unit: kg m
  - name: beta24:I_xy[panda_joint5]
    expression: I_xy[panda_joint5]
    urdf: -0.0015152444733270301
    delta: 0.0007253950969387134
    stderr: 0.0027978485701419735
    identified: -0.0007898493763883167
    unit: kg m^2
  - name: beta25:I_yy[panda_joint5]
    expression: I_yy[panda_joint5] - 1 I_yy[panda_joint2] - 0.768 mc_y[panda_joint4] + 1 I_xx[panda_joint4] + 0.632 mc_y[panda_joint2]
      + 1 I_xx[panda_joint3] - 0.247312 m[panda_joint7] - 0.247312 m[panda_joint5] + 1 I_xx[panda_joint2] - 0.247312 m[panda_joint6]
      - 0.099856 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.9293365578688608
    delta: 0.04647549545705825
    stderr: 0.0636248962242072
    identified: -1.8828610624118025
    unit: kg m^2
  - name: beta26:I_xz[panda_joint5]
    expression: I_xz[panda_joint5]
    urdf: -0.004600245517563105
    delta: 0.008319695983238399
    stderr: 0.0024434713704390727
    identified: 0.0037194504656752935
    unit: kg m^2
  - name: beta27:I_yz[panda_joint5]
    expression: I_yz[panda_joint5]
    urdf: 0.0021640520520981297
    delta: 0.014014809274258449
    stderr: 0.003459513093065525
    identified: 0.01617886132635658
    unit: kg m^2
  - name: beta28:I_zz[panda_joint5]
    expression: I_zz[panda_joint5] + 1 I_yy[panda_joint2] + 0.768 mc_y[panda_joint4] - 1 I_xx[panda_joint5] - 1 I_xx[panda_joint4]
      - 0.632 mc_y[panda_joint2] - 1 I_xx[panda_joint3] + 0.247312 m[panda_joint7] + 0.247312 m[panda_joint5] - 1 I_xx[panda_joint2]
      + 0.247312 m[panda_joint6] + 0.099856 m[panda_joint4] + 0.099856 m[panda_joint3]
    urdf: 1.9322388699989153
    delta: -0.018732026425620548
    stderr: 0.06404498531013673
    identified: 1.9135068435732947
    unit: kg m^2
  - name: beta29:mc_x[panda_joint6]
    expression: mc_x[panda_joint6] + 0.088 m[panda_joint7]
    urdf: 0.23184755269500007
    delta: -0.05611001499954612
    stderr: 0.0008086984533412167
    identified: 0.17573753769545394
    unit: kg m
  - name: beta30:I_xx[panda_joint6]
    expression: I_xx[panda_joint6] - 1 I_yy[panda_joint2] - 1 I_zz[panda_joint6] - 0.768 mc_y[panda_joint4] + 1 I_xx[panda_joint5]
      + 1 I_xx[panda_joint4] + 0.632 mc_y[panda_joint2] + 1 I_xx[panda_joint3] - 0.255056 m[panda_joint7] - 0.247312 m[panda_joint5]
      + 1 I_xx[panda_joint2] - 0.247312 m[panda_joint6] - 0.099856 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.9422647814761544
    delta: 0.03768250938714852
    stderr: 0.06409320476972002
    identified: -1.904582272089006
    unit: kg m^2
  - name: beta31:I_xy[panda_joint6]
    expression: I_xy[panda_joint6] + 0.088 mc_y[panda_joint6]
    urdf: -0.0005462437073966804
    delta: 0.0004042250384281858
    stderr: 0.0013478256158035511
    identified: -0.00014201866896849458
    unit: kg m^2
  - name: beta32:I_yy[panda_joint6]
    expression: I_yy[panda_joint6] - 1 I_yy[panda_joint2] - 0.768 mc_y[panda_joint4] + 1 I_xx[panda_joint5] + 1 I_xx[panda_joint4]
      + 0.632 mc_y[panda_joint2] + 1 I_xx[panda_joint3] - 0.239568 m[panda_joint7] - 0.247312 m[panda_joint5] + 1 I_xx[panda_joint2]
      - 0.247312 m[panda_joint6] - 0.099856 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.89922027073498
    delta: 0.01760753203146872
    stderr: 0.06413169127088879
    identified: -1.881612738703511
    unit: kg m^2
  - name: beta33:I_xz[panda_joint6]
    expression: I_xz[panda_joint6]
    urdf: -0.00010375891721868492
    delta: 0.003346366879049528
    stderr: 0.0014309337147657324
    identified: 0.003242607961830843
    unit: kg m^2
  - name: beta34:I_yz[panda_joint6]
    expression: I_yz[panda_joint6]
    urdf: 9.3569097314605e-05
    delta: 0.0032107344167490504
    stderr: 0.0015831626019883727
    identified: 0.0033043035140636555
    unit: kg m^2
  - name: beta35:mc_x[panda_joint7]
    expression: mc_x[panda_joint7]
    urdf: 0.0025736053713382055
    delta: -0.0023840456675306115
    stderr: 0.0005098034214828414
    identified: 0.00018955970380759397
    unit: kg m
  - name: beta36:mc_y[panda_joint7]
    expression: mc_y[panda_joint7]
    urdf: 0.002034439958661797
    delta: -0.0010327579537507227
    stderr: 0.00040893083629507524
    identified: 0.0010016820049110742
    unit: kg m
  - name: beta37:mc_z[panda_joint7]
    expression: mc_z[panda_joint7] - 1 mc_y[panda_joint6]
    urdf: 0.173804705569
    delta: -0.11105247232084545
    stderr: 0.0005602092653658713
    identified: 0.06275223324815454
    unit: kg m
  - name: beta38:I_xx[panda_joint7]
    expression: I_xx[panda_joint7] + 1 I_zz[panda_joint6] + 0.007744 m[panda_joint7]
    urdf: 0.0550092257891886
    delta: -0.044247224446453765
    stderr: 0.002083459321183756
    identified: 0.010762001342734834
    unit: kg m^2
  - name: beta39:I_xy[panda_joint7]
    expression: I_xy[panda_joint7]
    urdf: 0.0003913912816842479
    delta: -0.0051611553758255675
    stderr: 0.0009444467104683999
    identified: -0.00476976409414132
    unit: kg m^2
  - name: beta40:I_yy[panda_joint7]
    expression: I_yy[panda_joint7] + 1 I_zz[panda_joint6] + 0.007744 m[panda_joint7]
    urdf: 0.05258828201066745
    delta: -0.03863604713773495
    stderr: 0.001994548384675274
    identified: 0.013952234872932505
    unit: kg m^2
  - name: beta41:I_xz[panda_joint7]
    expression: I_xz[panda_joint7]
    urdf: -0.000965305169919112
    delta: -0.0006574896535891664
    stderr: 0.0010233971930583361
    identified: -0.0016227948235082784
    unit: kg m^2
  - name: beta42:I_yz[panda_joint7]
    expression: I_yz[panda_joint7]
    urdf: -0.0012555365982728983
    delta: -0.002014225934681594
    stderr: 0.001104190180859686
    identified: -0.003269762532954492
    unit: kg m^2
  - name: beta43:I_zz[panda_joint7]
    expression: I_zz[panda_joint7]
    urdf: 0.006684151967360946
    delta: -0.008410495763079635
    stderr: 0.0012202674771214532
    identified: -0.0017263437957186888
    unit: kg m^2
  joints:
  - 1
  - 2
  - 3
  - 4
  - 5
  - 6
  - 7
