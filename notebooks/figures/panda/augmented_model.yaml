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
        value: 0.019359258303387302
        stderr: 0.06479428858592969
        unit: N m s/rad
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: -0.17241276490973323
        stderr: 0.023813650044780598
        unit: N m
    flags: []
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.28819844108848836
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
        value: 0.2789154719384863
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
        value: 0.23137454479082484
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
        value: 0.5667275439994134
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
        value: 0.3049349736944659
        stderr: 0.005715508074213946
        unit: N m
    flags: []
  - effect: position_ripple
    meaning: position ripple of period 3.142 rad (cogging / transmission)
    hyper:
      period_rad: 3.141592653589793
    parameters:
      a_sin:
        value: 0.04909623812774446
        stderr: 0.01498004029416155
        unit: N m
      b_cos:
        value: -0.06240601491316129
        stderr: 0.010319061392131009
        unit: N m
    flags: []
  - effect: torque_gain
    meaning: torque constant / gear-ratio error, residual proportional to the nominal model torque
    hyper: {}
    parameters:
      g:
        value: -0.056226865044706635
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
        value: 0.15079777974830175
        stderr: 0.0030456663305951518
        unit: N m
    flags: []
  - effect: position_ripple
    meaning: position ripple of period 6.283 rad (cogging / transmission)
    hyper:
      period_rad: 6.283185307179586
    parameters:
      a_sin:
        value: 0.0657672040062006
        stderr: 0.004240027862241598
        unit: N m
      b_cos:
        value: -0.08373269837339947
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
        value: 0.26724745739851263
        stderr: 0.0028368456284397696
        unit: N m
    flags: []
  - effect: position_ripple
    meaning: position ripple of period 1.571 rad (cogging / transmission)
    hyper:
      period_rad: 1.5707963267948966
    parameters:
      a_sin:
        value: 0.0061529329409639195
        stderr: 0.0039620164639325535
        unit: N m
      b_cos:
        value: 0.024978320333405028
        stderr: 0.0037537024318924734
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
    delta: -0.016860952573156056
    stderr: 0.025088493185702325
    identified: 0.02047649591625012
    unit: kg m^2
  - name: beta02:mc_x[panda_joint2]
    expression: mc_x[panda_joint2]
    urdf: -0.002031994566
    delta: 0.03405285189701557
    stderr: 0.005753921451851189
    identified: 0.03202085733101557
    unit: kg m
  - name: beta03:I_xy[panda_joint2]
    expression: I_xy[panda_joint2]
    urdf: -0.00398335888393552
    delta: -0.005023184870490752
    stderr: 0.025083220727695334
    identified: -0.009006543754426272
    unit: kg m^2
  - name: beta04:I_xz[panda_joint2]
    expression: I_xz[panda_joint2]
    urdf: 0.01026110182100817
    delta: -0.02040974195277172
    stderr: 0.0296845951788606
    identified: -0.010148640131763552
    unit: kg m^2
  - name: beta05:I_yz[panda_joint2]
    expression: I_yz[panda_joint2]
    urdf: 0.0007689361029464
    delta: -0.011285225965663025
    stderr: 0.020262246790359616
    identified: -0.010516289862716625
    unit: kg m^2
  - name: beta06:I_zz[panda_joint2]
    expression: I_zz[panda_joint2] + 1 I_yy[panda_joint2] - 1 I_xx[panda_joint2]
    urdf: 0.046155764989863596
    delta: -0.028361702304089756
    stderr: 0.06589345301638108
    identified: 0.01779406268577384
    unit: kg m^2
  - name: beta07:mc_x[panda_joint3]
    expression: mc_x[panda_joint3] + 0.0825 m[panda_joint7] + 0.0825 m[panda_joint5] + 0.0825 m[panda_joint6] + 0.0825 m[panda_joint4]
    urdf: 0.7468579598719999
    delta: -0.011663981354500362
    stderr: 0.006853778205280295
    identified: 0.7351939785174996
    unit: kg m
  - name: beta08:mc_z[panda_joint3]
    expression: mc_z[panda_joint3] - 1 mc_y[panda_joint2] + 0.316 m[panda_joint7] + 0.316 m[panda_joint5] + 0.316 m[panda_joint6]
      + 0.316 m[panda_joint4] + 0.316 m[panda_joint3]
    urdf: 3.344500043512002
    delta: -0.18644533634804808
    stderr: 0.011445718962277128
    identified: 3.158054707163954
    unit: kg m
  - name: beta09:I_xy[panda_joint3]
    expression: I_xy[panda_joint3] + 0.0825 mc_y[panda_joint3]
    urdf: 0.0022068229064842564
    delta: 0.0065039782675036985
    stderr: 0.02043478633978383
    identified: 0.008710801173987955
    unit: kg m^2
  - name: beta10:I_yy[panda_joint3]
    expression: I_yy[panda_joint3] - 1 I_yy[panda_joint2] + 0.632 mc_y[panda_joint2] - 0.0930497 m[panda_joint7] - 0.0930497
      m[panda_joint5] + 1 I_xx[panda_joint2] - 0.0930497 m[panda_joint6] - 0.0930497 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.0430374277361067
    delta: -0.09313409250751549
    stderr: 0.061821276323102504
    identified: -1.1361715202436222
    unit: kg m^2
  - name: beta11:I_xz[panda_joint3]
    expression: I_xz[panda_joint3]
    urdf: -0.005487648106562255
    delta: 0.02406324359001881
    stderr: 0.015569809224377252
    identified: 0.018575595483456553
    unit: kg m^2
  - name: beta12:I_yz[panda_joint3]
    expression: I_yz[panda_joint3]
    urdf: -0.0043772571218395825
    delta: 0.008181551314355513
    stderr: 0.0167517510603462
    identified: 0.00380429419251593
    unit: kg m^2
  - name: beta13:I_zz[panda_joint3]
    expression: I_zz[panda_joint3] + 1 I_yy[panda_joint2] - 0.632 mc_y[panda_joint2] - 1 I_xx[panda_joint3] + 0.106662 m[panda_joint7]
      + 0.106662 m[panda_joint5] - 1 I_xx[panda_joint2] + 0.106662 m[panda_joint6] + 0.106662 m[panda_joint4] + 0.099856 m[panda_joint3]
    urdf: 1.1662422697891621
    delta: 0.11685554079805288
    stderr: 0.06234427916463244
    identified: 1.283097810587215
    unit: kg m^2
  - name: beta14:mc_x[panda_joint4]
    expression: mc_x[panda_joint4] - 0.0825 m[panda_joint7] - 0.0825 m[panda_joint5] - 0.0825 m[panda_joint6]
    urdf: -0.5527802746499992
    delta: 0.07913667242331078
    stderr: 0.006022471536661091
    identified: -0.47364360222668844
    unit: kg m
  - name: beta15:mc_z[panda_joint4]
    expression: mc_z[panda_joint4] - 1 mc_y[panda_joint3]
    urdf: -0.028227094878000028
    delta: 0.03760834200506714
    stderr: 0.006301535729852829
    identified: 0.009381247127067109
    unit: kg m
  - name: beta16:I_xy[panda_joint4]
    expression: I_xy[panda_joint4] - 0.0825 mc_y[panda_joint4]
    urdf: -0.0031923204867867067
    delta: -0.009673938225429253
    stderr: 0.007323199498731055
    identified: -0.01286625871221596
    unit: kg m^2
  - name: beta17:I_yy[panda_joint4]
    expression: I_yy[panda_joint4] - 1 I_yy[panda_joint2] + 0.632 mc_y[panda_joint2] + 1 I_xx[panda_joint3] - 0.0930498 m[panda_joint7]
      - 0.0930497 m[panda_joint5] + 1 I_xx[panda_joint2] - 0.0930497 m[panda_joint6] - 0.099856 m[panda_joint4] - 0.099856
      m[panda_joint3]
    urdf: -1.0314415636409409
    delta: -0.12026383201211673
    stderr: 0.06227362554948542
    identified: -1.1517053956530576
    unit: kg m^2
  - name: beta18:I_xz[panda_joint4]
    expression: I_xz[panda_joint4]
    urdf: 0.003905355026276097
    delta: -0.0052400782048491155
    stderr: 0.01062281878134656
    identified: -0.0013347231785730187
    unit: kg m^2
  - name: beta19:I_yz[panda_joint4]
    expression: I_yz[panda_joint4]
    urdf: -0.0016444875773692635
    delta: -0.013712235212675256
    stderr: 0.010720509540785439
    identified: -0.015356722790044519
    unit: kg m^2
  - name: beta20:I_zz[panda_joint4]
    expression: I_zz[panda_joint4] + 1 I_yy[panda_joint2] - 1 I_xx[panda_joint4] - 0.632 mc_y[panda_joint2] - 1 I_xx[panda_joint3]
      + 0.106662 m[panda_joint7] + 0.106662 m[panda_joint5] - 1 I_xx[panda_joint2] + 0.106662 m[panda_joint6] + 0.099856 m[panda_joint4]
      + 0.099856 m[panda_joint3]
    urdf: 1.1334818359545717
    delta: 0.08976334197195245
    stderr: 0.06602892534975381
    identified: 1.223245177926524
    unit: kg m^2
  - name: beta21:mc_x[panda_joint5]
    expression: mc_x[panda_joint5]
    urdf: -0.014653732538
    delta: 0.02033900470426526
    stderr: 0.0010308849587784422
    identified: 0.005685272166265262
    unit: kg m
  - name: beta22:mc_y[panda_joint5]
    expression: mc_y[panda_joint5] - 1 mc_z[panda_joint6]
    urdf: 0.067870631425
    delta: 0.02798038071494929
    stderr: 0.0022324546583764125
    identified: 0.09585101213994929
    unit: kg m
  - name: beta23:mc_z[panda_joint5]
    expression: mc_z[panda_joint5] + 1 mc_y[panda_joint4] + 0.384 m[panda_joint7] + 0.384 m[panda_joint5] + 0.384 m[panda_joint6]
    urdf: 2.0125235536029997
    delta: -0.2974409942019729
    stderr: 0.0028925651746836267
    identified: 1.7150825594010268
    unit: kg m
  - name: beta24:I_xy[panda_joint5]
    expression: I_xy[panda_joint5]
    urdf: -0.0015152444733270301
    delta: 0.0022759047433730077
    stderr: 0.0027978485701419735
    identified: 0.0007606602700459776
    unit: kg m^2
  - name: beta25:I_yy[panda_joint5]
    expression: I_yy[panda_joint5] - 1 I_yy[panda_joint2] - 0.768 mc_y[panda_joint4] + 1 I_xx[panda_joint4] + 0.632 mc_y[panda_joint2]
      + 1 I_xx[panda_joint3] - 0.247312 m[panda_joint7] - 0.247312 m[panda_joint5] + 1 I_xx[panda_joint2] - 0.247312 m[panda_joint6]
      - 0.099856 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.9293365578688608
    delta: -0.032023999333450924
    stderr: 0.0636248962242072
    identified: -1.9613605572023118
    unit: kg m^2
  - name: beta26:I_xz[panda_joint5]
    expression: I_xz[panda_joint5]
    urdf: -0.004600245517563105
    delta: 0.00926907651330224
    stderr: 0.0024434713704390727
    identified: 0.004668830995739135
    unit: kg m^2
  - name: beta27:I_yz[panda_joint5]
    expression: I_yz[panda_joint5]
    urdf: 0.0021640520520981297
    delta: 0.012071508032848819
    stderr: 0.003459513093065525
    identified: 0.014235560084946948
    unit: kg m^2
  - name: beta28:I_zz[panda_joint5]
    expression: I_zz[panda_joint5] + 1 I_yy[panda_joint2] + 0.768 mc_y[panda_joint4] - 1 I_xx[panda_joint5] - 1 I_xx[panda_joint4]
      - 0.632 mc_y[panda_joint2] - 1 I_xx[panda_joint3] + 0.247312 m[panda_joint7] + 0.247312 m[panda_joint5] - 1 I_xx[panda_joint2]
      + 0.247312 m[panda_joint6] + 0.099856 m[panda_joint4] + 0.099856 m[panda_joint3]
    urdf: 1.9322388699989153
    delta: 0.04381816607629361
    stderr: 0.06404498531013673
    identified: 1.9760570360752088
    unit: kg m^2
  - name: beta29:mc_x[panda_joint6]
    expression: mc_x[panda_joint6] + 0.088 m[panda_joint7]
    urdf: 0.23184755269500007
    delta: -0.05704758792461687
    stderr: 0.0008086984533412167
    identified: 0.1747999647703832
    unit: kg m
  - name: beta30:I_xx[panda_joint6]
    expression: I_xx[panda_joint6] - 1 I_yy[panda_joint2] - 1 I_zz[panda_joint6] - 0.768 mc_y[panda_joint4] + 1 I_xx[panda_joint5]
      + 1 I_xx[panda_joint4] + 0.632 mc_y[panda_joint2] + 1 I_xx[panda_joint3] - 0.255056 m[panda_joint7] - 0.247312 m[panda_joint5]
      + 1 I_xx[panda_joint2] - 0.247312 m[panda_joint6] - 0.099856 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.9422647814761544
    delta: -0.033924612056117465
    stderr: 0.06409320476972002
    identified: -1.9761893935322719
    unit: kg m^2
  - name: beta31:I_xy[panda_joint6]
    expression: I_xy[panda_joint6] + 0.088 mc_y[panda_joint6]
    urdf: -0.0005462437073966804
    delta: 0.00047649651163465524
    stderr: 0.0013478256158035511
    identified: -6.974719576202513e-05
    unit: kg m^2
  - name: beta32:I_yy[panda_joint6]
    expression: I_yy[panda_joint6] - 1 I_yy[panda_joint2] - 0.768 mc_y[panda_joint4] + 1 I_xx[panda_joint5] + 1 I_xx[panda_joint4]
      + 0.632 mc_y[panda_joint2] + 1 I_xx[panda_joint3] - 0.239568 m[panda_joint7] - 0.247312 m[panda_joint5] + 1 I_xx[panda_joint2]
      - 0.247312 m[panda_joint6] - 0.099856 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.89922027073498
    delta: -0.05230638597483659
    stderr: 0.06413169127088879
    identified: -1.9515266567098164
    unit: kg m^2
  - name: beta33:I_xz[panda_joint6]
    expression: I_xz[panda_joint6]
    urdf: -0.00010375891721868492
    delta: 6.026384817159997e-05
    stderr: 0.0014309337147657324
    identified: -4.349506904708495e-05
    unit: kg m^2
  - name: beta34:I_yz[panda_joint6]
    expression: I_yz[panda_joint6]
    urdf: 9.3569097314605e-05
    delta: 0.001123503615708292
    stderr: 0.0015831626019883727
    identified: 0.0012170727130228968
    unit: kg m^2
  - name: beta35:mc_x[panda_joint7]
    expression: mc_x[panda_joint7]
    urdf: 0.0025736053713382055
    delta: -0.0014890889036309719
    stderr: 0.0005098034214828414
    identified: 0.0010845164677072336
    unit: kg m
  - name: beta36:mc_y[panda_joint7]
    expression: mc_y[panda_joint7]
    urdf: 0.002034439958661797
    delta: -0.0012137073873281542
    stderr: 0.00040893083629507524
    identified: 0.0008207325713336427
    unit: kg m
  - name: beta37:mc_z[panda_joint7]
    expression: mc_z[panda_joint7] - 1 mc_y[panda_joint6]
    urdf: 0.173804705569
    delta: -0.11040885592996334
    stderr: 0.0005602092653658713
    identified: 0.06339584963903665
    unit: kg m
  - name: beta38:I_xx[panda_joint7]
    expression: I_xx[panda_joint7] + 1 I_zz[panda_joint6] + 0.007744 m[panda_joint7]
    urdf: 0.0550092257891886
    delta: -0.03717836106249221
    stderr: 0.002083459321183756
    identified: 0.017830864726696385
    unit: kg m^2
  - name: beta39:I_xy[panda_joint7]
    expression: I_xy[panda_joint7]
    urdf: 0.0003913912816842479
    delta: -0.0017856453031214565
    stderr: 0.0009444467104683999
    identified: -0.0013942540214372085
    unit: kg m^2
  - name: beta40:I_yy[panda_joint7]
    expression: I_yy[panda_joint7] + 1 I_zz[panda_joint6] + 0.007744 m[panda_joint7]
    urdf: 0.05258828201066745
    delta: -0.033626168201849195
    stderr: 0.001994548384675274
    identified: 0.018962113808818258
    unit: kg m^2
  - name: beta41:I_xz[panda_joint7]
    expression: I_xz[panda_joint7]
    urdf: -0.000965305169919112
    delta: -0.0007913070482229289
    stderr: 0.0010233971930583361
    identified: -0.001756612218142041
    unit: kg m^2
  - name: beta42:I_yz[panda_joint7]
    expression: I_yz[panda_joint7]
    urdf: -0.0012555365982728983
    delta: 6.89779764103781e-05
    stderr: 0.001104190180859686
    identified: -0.0011865586218625201
    unit: kg m^2
  - name: beta43:I_zz[panda_joint7]
    expression: I_zz[panda_joint7]
    urdf: 0.006684151967360946
    delta: -0.0036747052006005166
    stderr: 0.0012202674771214532
    identified: 0.0030094467667604293
    unit: kg m^2
  standard_parameters:
    m[panda_joint1]: 4.970687597442717
    mc_x[panda_joint1]: 3.883257867725448e-05
    mc_y[panda_joint1]: 7.207475007105224e-05
    mc_z[panda_joint1]: -0.23670884676156148
    I_xx[panda_joint1]: 0.7163114858380233
    I_xy[panda_joint1]: -2.128088911993874e-08
    I_yy[panda_joint1]: 0.7163114402244585
    I_xz[panda_joint1]: 7.743110310617397e-05
    I_yz[panda_joint1]: 0.00019669124482646003
    I_zz[panda_joint1]: 6.242738680509174e-08
    m[panda_joint2]: 6.680234710010702
    mc_x[panda_joint2]: 0.03202085733101557
    mc_y[panda_joint2]: -0.32193508845943763
    mc_z[panda_joint2]: 0.03202841129175793
    I_xx[panda_joint2]: 0.039823108487152585
    I_xy[panda_joint2]: -0.009006543754426272
    I_yy[panda_joint2]: 0.020476433488863317
    I_xz[panda_joint2]: -0.010148640131763552
    I_yz[panda_joint2]: -0.010516289862716625
    I_zz[panda_joint2]: 0.03714073768406309
    m[panda_joint3]: 6.155016909778225
    mc_x[panda_joint3]: 0.18325078769851505
    mc_y[panda_joint3]: -0.019823702044844266
    mc_z[panda_joint3]: -1.222975401134486
    I_xx[panda_joint3]: 0.26145503120809077
    I_xy[panda_joint3]: 0.010346256592687607
    I_yy[panda_joint3]: 0.28508349369101
    I_xz[panda_joint3]: 0.018575595483456553
    I_yz[panda_joint3]: 0.00380429419251593
    I_zz[panda_joint3]: 0.032227201375541054
    m[panda_joint4]: 1.9714999837194458
    mc_x[panda_joint4]: -0.08434916006455902
    mc_y[panda_joint4]: 0.30266191277798005
    mc_z[panda_joint4]: -0.010442454917777164
    I_xx[panda_joint4]: 0.08047930102453998
    I_xy[panda_joint4]: 0.012103349091967433
    I_yy[panda_joint4]: 0.021513108837674468
    I_xz[panda_joint4]: -0.0013347231785730196
    I_yz[panda_joint4]: -0.015356722790044519
    I_zz[panda_joint4]: 0.0662723915035806
    m[panda_joint5]: 1.9297743849954787
    mc_x[panda_joint5]: 0.005685272166265262
    mc_y[panda_joint5]: 0.07098344663412681
    mc_z[panda_joint5]: -0.3995680296225054
    I_xx[panda_joint5]: 0.08713448300546332
    I_xy[panda_joint5]: 0.0007606602700459776
    I_yy[panda_joint5]: 0.09174343843403557
    I_xz[panda_joint5]: 0.004668830995739137
    I_yz[panda_joint5]: 0.014235560084946947
    I_zz[panda_joint5]: 0.010087523444323548
    m[panda_joint6]: 2.7350435560885993
    mc_x[panda_joint6]: 0.17005653861284306
    mc_y[panda_joint6]: -0.060359085976868135
    mc_z[panda_joint6]: -0.024867565505822475
    I_xx[panda_joint6]: 0.005097468168589253
    I_xy[panda_joint6]: 0.005241852370202358
    I_yy[panda_joint6]: 0.014025434419205165
    I_xz[panda_joint6]: -4.3495069047084954e-05
    I_yz[panda_joint6]: 0.0012170727130228968
    I_zz[panda_joint6]: 0.014899927568112918
    m[panda_joint7]: 0.05390256997204679
    mc_x[panda_joint7]: 0.0010845164677072336
    mc_y[panda_joint7]: 0.0008207325713336427
    mc_z[panda_joint7]: 0.003036763662168568
    I_xx[panda_joint7]: 0.0025135156567199363
    I_xy[panda_joint7]: -0.001394254021437208
    I_yy[panda_joint7]: 0.0036447647388417985
    I_xz[panda_joint7]: -0.0017566122181420407
    I_yz[panda_joint7]: -0.0011865586218625201
    I_zz[panda_joint7]: 0.003009446766760429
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
  - effect: stribeck_friction
    joint: 7
    parameter: F_s
    bound: '>= 0'
  - effect: viscous_friction
    joint: 1
    parameter: F_v
    bound: '>= 0'
  - effect: rigid_body_parameters
    joint: 1
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint1; without the constraint: smallest eigenvalue -0.0176)'
  - effect: rigid_body_parameters
    joint: 2
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint2; without the constraint: smallest eigenvalue -0.108)'
  - effect: rigid_body_parameters
    joint: 3
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint3; without the constraint: smallest eigenvalue -0.0841)'
  - effect: rigid_body_parameters
    joint: 4
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint4; without the constraint: smallest eigenvalue -0.0823)'
  - effect: rigid_body_parameters
    joint: 5
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint5; without the constraint: smallest eigenvalue -0.0083)'
  - effect: rigid_body_parameters
    joint: 6
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint6; without the constraint: smallest eigenvalue -0.0167)'
  - effect: rigid_body_parameters
    joint: 7
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint7; without the constraint: smallest eigenvalue -0.00622)'
  lambda: 0.0
  validation: the held-out part of the fitted log
