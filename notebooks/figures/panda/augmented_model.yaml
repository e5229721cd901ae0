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
        value: 0.007982299550401821
        stderr: 0.06453888015101099
        unit: N m s/rad
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: -0.17079030960707633
        stderr: 0.02373365179217384
        unit: N m
    flags: []
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.2925304158925596
        stderr: 0.048774956097441854
        unit: N m
    flags: []
  2:panda_joint2:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.2534792423777735
        stderr: 0.03365441399501482
        unit: N m
    flags: []
  3:panda_joint3:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.22999529707909583
        stderr: 0.02627414987183942
        unit: N m
    flags: []
  4:panda_joint4:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.5698106157600165
        stderr: 0.026758317266896762
        unit: N m
    flags: []
  5:panda_joint5:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.2944371551017694
        stderr: 0.00887540373340743
        unit: N m
    flags: []
  - effect: torque_gain
    meaning: torque constant / gear-ratio error, residual proportional to the nominal model torque
    hyper: {}
    parameters:
      g:
        value: -0.06850345214350356
        stderr: 0.007603155649408021
        unit: '1'
    flags: []
  - effect: position_ripple
    meaning: position ripple of period 2.094 rad (cogging / transmission)
    hyper:
      period_rad: 2.0943951023931953
    parameters:
      a_sin:
        value: 0.055706419488579045
        stderr: 0.008298725254639065
        unit: N m
      b_cos:
        value: 0.0013376765757336455
        stderr: 0.007254484930698462
        unit: N m
    flags: []
  - effect: viscous_friction
    meaning: 'viscous friction F_v dq (same column as rotor/actuator damping: identified together)'
    hyper: {}
    parameters:
      F_v:
        value: 0.04949235285938009
        stderr: 0.011947669616037656
        unit: N m s/rad
    flags: []
  6:panda_joint6:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.15369423020524253
        stderr: 0.0033113059834368524
        unit: N m
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: 0.07545690029908055
        stderr: 0.00333196634087012
        unit: N m
    flags: []
  7:panda_joint7:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.26772234247573456
        stderr: 0.002932913203659629
        unit: N m
    flags: []
  - effect: position_ripple
    meaning: position ripple of period 1.571 rad (cogging / transmission)
    hyper:
      period_rad: 1.5707963267948966
    parameters:
      a_sin:
        value: 0.007474138654173999
        stderr: 0.004083031836921789
        unit: N m
      b_cos:
        value: 0.02613954741946137
        stderr: 0.003874718173178663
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
    delta: -0.016883440654307857
    stderr: 0.024926045133285685
    identified: 0.02045400783509832
    unit: kg m^2
  - name: beta02:mc_x[panda_joint2]
    expression: mc_x[panda_joint2]
    urdf: -0.002031994566
    delta: 0.031944742610929173
    stderr: 0.005679062316922158
    identified: 0.029912748044929174
    unit: kg m
  - name: beta03:I_xy[panda_joint2]
    expression: I_xy[panda_joint2]
    urdf: -0.00398335888393552
    delta: -0.0012298081747655315
    stderr: 0.02494285736133798
    identified: -0.005213167058701051
    unit: kg m^2
  - name: beta04:I_xz[panda_joint2]
    expression: I_xz[panda_joint2]
    urdf: 0.01026110182100817
    delta: -0.019777837396204145
    stderr: 0.029488313482273442
    identified: -0.009516735575195976
    unit: kg m^2
  - name: beta05:I_yz[panda_joint2]
    expression: I_yz[panda_joint2]
    urdf: 0.0007689361029464
    delta: -0.011446915847011975
    stderr: 0.020093896778411256
    identified: -0.010677979744065575
    unit: kg m^2
  - name: beta06:I_zz[panda_joint2]
    expression: I_zz[panda_joint2] + 1 I_yy[panda_joint2] - 1 I_xx[panda_joint2]
    urdf: 0.046155764989863596
    delta: -0.03159592866292224
    stderr: 0.06534546443613189
    identified: 0.014559836326941356
    unit: kg m^2
  - name: beta07:mc_x[panda_joint3]
    expression: mc_x[panda_joint3] + 0.0825 m[panda_joint7] + 0.0825 m[panda_joint5] + 0.0825 m[panda_joint6] + 0.0825 m[panda_joint4]
    urdf: 0.7468579598719999
    delta: -0.0121265196165603
    stderr: 0.006760919249911091
    identified: 0.7347314402554396
    unit: kg m
  - name: beta08:mc_z[panda_joint3]
    expression: mc_z[panda_joint3] - 1 mc_y[panda_joint2] + 0.316 m[panda_joint7] + 0.316 m[panda_joint5] + 0.316 m[panda_joint6]
      + 0.316 m[panda_joint4] + 0.316 m[panda_joint3]
    urdf: 3.344500043512002
    delta: -0.193064499645838
    stderr: 0.011346229653501669
    identified: 3.151435543866164
    unit: kg m
  - name: beta09:I_xy[panda_joint3]
    expression: I_xy[panda_joint3] + 0.0825 mc_y[panda_joint3]
    urdf: 0.0022068229064842564
    delta: 0.003271904291088605
    stderr: 0.02027407032612759
    identified: 0.005478727197572862
    unit: kg m^2
  - name: beta10:I_yy[panda_joint3]
    expression: I_yy[panda_joint3] - 1 I_yy[panda_joint2] + 0.632 mc_y[panda_joint2] - 0.0930497 m[panda_joint7] - 0.0930497
      m[panda_joint5] + 1 I_xx[panda_joint2] - 0.0930497 m[panda_joint6] - 0.0930497 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.0430374277361067
    delta: -0.06752136259164111
    stderr: 0.061535146576562144
    identified: -1.1105587903277478
    unit: kg m^2
  - name: beta11:I_xz[panda_joint3]
    expression: I_xz[panda_joint3]
    urdf: -0.005487648106562255
    delta: 0.018418345888311073
    stderr: 0.01540315777673243
    identified: 0.012930697781748818
    unit: kg m^2
  - name: beta12:I_yz[panda_joint3]
    expression: I_yz[panda_joint3]
    urdf: -0.0043772571218395825
    delta: 0.013982096259576648
    stderr: 0.016623988226715264
    identified: 0.009604839137737065
    unit: kg m^2
  - name: beta13:I_zz[panda_joint3]
    expression: I_zz[panda_joint3] + 1 I_yy[panda_joint2] - 0.632 mc_y[panda_joint2] - 1 I_xx[panda_joint3] + 0.106662 m[panda_joint7]
      + 0.106662 m[panda_joint5] - 1 I_xx[panda_joint2] + 0.106662 m[panda_joint6] + 0.106662 m[panda_joint4] + 0.099856 m[panda_joint3]
    urdf: 1.1662422697891621
    delta: 0.0936363821795477
    stderr: 0.061971553175529416
    identified: 1.2598786519687097
    unit: kg m^2
  - name: beta14:mc_x[panda_joint4]
    expression: mc_x[panda_joint4] - 0.0825 m[panda_joint7] - 0.0825 m[panda_joint5] - 0.0825 m[panda_joint6]
    urdf: -0.5527802746499992
    delta: 0.07923816458411019
    stderr: 0.005919015062508012
    identified: -0.47354211006588903
    unit: kg m
  - name: beta15:mc_z[panda_joint4]
    expression: mc_z[panda_joint4] - 1 mc_y[panda_joint3]
    urdf: -0.028227094878000028
    delta: 0.03344991837673226
    stderr: 0.006241044189841808
    identified: 0.0052228234987322306
    unit: kg m
  - name: beta16:I_xy[panda_joint4]
    expression: I_xy[panda_joint4] - 0.0825 mc_y[panda_joint4]
    urdf: -0.0031923204867867067
    delta: -0.011709601077282432
    stderr: 0.00727883264683093
    identified: -0.014901921564069139
    unit: kg m^2
  - name: beta17:I_yy[panda_joint4]
    expression: I_yy[panda_joint4] - 1 I_yy[panda_joint2] + 0.632 mc_y[panda_joint2] + 1 I_xx[panda_joint3] - 0.0930498 m[panda_joint7]
      - 0.0930497 m[panda_joint5] + 1 I_xx[panda_joint2] - 0.0930497 m[panda_joint6] - 0.099856 m[panda_joint4] - 0.099856
      m[panda_joint3]
    urdf: -1.0314415636409409
    delta: -0.10026571490685174
    stderr: 0.061910971073836106
    identified: -1.1317072785477926
    unit: kg m^2
  - name: beta18:I_xz[panda_joint4]
    expression: I_xz[panda_joint4]
    urdf: 0.003905355026276097
    delta: -0.0051777790533734745
    stderr: 0.010547840092767597
    identified: -0.0012724240270973776
    unit: kg m^2
  - name: beta19:I_yz[panda_joint4]
    expression: I_yz[panda_joint4]
    urdf: -0.0016444875773692635
    delta: -0.008497513429250094
    stderr: 0.010634133622830347
    identified: -0.010142001006619357
    unit: kg m^2
  - name: beta20:I_zz[panda_joint4]
    expression: I_zz[panda_joint4] + 1 I_yy[panda_joint2] - 1 I_xx[panda_joint4] - 0.632 mc_y[panda_joint2] - 1 I_xx[panda_joint3]
      + 0.106662 m[panda_joint7] + 0.106662 m[panda_joint5] - 1 I_xx[panda_joint2] + 0.106662 m[panda_joint6] + 0.099856 m[panda_joint4]
      + 0.099856 m[panda_joint3]
    urdf: 1.1334818359545717
    delta: 0.06782303749337074
    stderr: 0.06572095499023609
    identified: 1.2013048734479426
    unit: kg m^2
  - name: beta21:mc_x[panda_joint5]
    expression: mc_x[panda_joint5]
    urdf: -0.014653732538
    delta: 0.01839090517142345
    stderr: 0.001105940283403062
    identified: 0.0037371726334234513
    unit: kg m
  - name: beta22:mc_y[panda_joint5]
    expression: mc_y[panda_joint5] - 1 mc_z[panda_joint6]
    urdf: 0.067870631425
    delta: 0.020323413645878315
    stderr: 0.0008710631685394665
    identified: 0.0881940450708783
    unit: kg m
  - name: beta23:mc_z[panda_joint5]
    expression: mc_z[panda_joint5] + 1 mc_y[panda_joint4] + 0.384 m[panda_joint7] + 0.384 m[panda_joint5] + 0.384 m[panda_joint6]
    urdf: 2.0125235536029997
    delta: -0.2997221567895639
    stderr: 0.002874895363769009
    identified: 1.712801396813436
    unit: kg m
  - name: beta24:I_xy[panda_joint5]
    expression: I_xy[panda_joint5]
    urdf: -0.0015152444733270301
    delta: 0.002644535594480791
    stderr: 0.0027846160410758465
    identified: 0.0011292911211537608
    unit: kg m^2
  - name: beta25:I_yy[panda_joint5]
    expression: I_yy[panda_joint5] - 1 I_yy[panda_joint2] - 0.768 mc_y[panda_joint4] + 1 I_xx[panda_joint4] + 0.632 mc_y[panda_joint2]
      + 1 I_xx[panda_joint3] - 0.247312 m[panda_joint7] - 0.247312 m[panda_joint5] + 1 I_xx[panda_joint2] - 0.247312 m[panda_joint6]
      - 0.099856 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.9293365578688608
    delta: -0.011394064084172241
    stderr: 0.06327804605461856
    identified: -1.9407306219530331
    unit: kg m^2
  - name: beta26:I_xz[panda_joint5]
    expression: I_xz[panda_joint5]
    urdf: -0.004600245517563105
    delta: 0.005109077976435806
    stderr: 0.002348526669584798
    identified: 0.000508832458872701
    unit: kg m^2
  - name: beta27:I_yz[panda_joint5]
    expression: I_yz[panda_joint5]
    urdf: 0.0021640520520981297
    delta: 0.0143074985961826
    stderr: 0.003262457372607284
    identified: 0.01647155064828073
    unit: kg m^2
  - name: beta28:I_zz[panda_joint5]
    expression: I_zz[panda_joint5] + 1 I_yy[panda_joint2] + 0.768 mc_y[panda_joint4] - 1 I_xx[panda_joint5] - 1 I_xx[panda_joint4]
      - 0.632 mc_y[panda_joint2] - 1 I_xx[panda_joint3] + 0.247312 m[panda_joint7] + 0.247312 m[panda_joint5] - 1 I_xx[panda_joint2]
      + 0.247312 m[panda_joint6] + 0.099856 m[panda_joint4] + 0.099856 m[panda_joint3]
    urdf: 1.9322388699989153
    delta: 0.013626065289299605
    stderr: 0.06363739284889125
    identified: 1.945864935288215
    unit: kg m^2
  - name: beta29:mc_x[panda_joint6]
    expression: mc_x[panda_joint6] + 0.088 m[panda_joint7]
    urdf: 0.23184755269500007
    delta: -0.053604051022362764
    stderr: 0.0007623590577940035
    identified: 0.1782435016726373
    unit: kg m
  - name: beta30:I_xx[panda_joint6]
    expression: I_xx[panda_joint6] - 1 I_yy[panda_joint2] - 1 I_zz[panda_joint6] - 0.768 mc_y[panda_joint4] + 1 I_xx[panda_joint5]
      + 1 I_xx[panda_joint4] + 0.632 mc_y[panda_joint2] + 1 I_xx[panda_joint3] - 0.255056 m[panda_joint7] - 0.247312 m[panda_joint5]
      + 1 I_xx[panda_joint2] - 0.247312 m[panda_joint6] - 0.099856 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.9422647814761544
    delta: -0.0005435552518748169
    stderr: 0.06374317236119972
    identified: -1.9428083367280293
    unit: kg m^2
  - name: beta31:I_xy[panda_joint6]
    expression: I_xy[panda_joint6] + 0.088 mc_y[panda_joint6]
    urdf: -0.0005462437073966804
    delta: -0.002185467722427924
    stderr: 0.001367804531661193
    identified: -0.0027317114298246042
    unit: kg m^2
  - name: beta32:I_yy[panda_joint6]
    expression: I_yy[panda_joint6] - 1 I_yy[panda_joint2] - 0.768 mc_y[panda_joint4] + 1 I_xx[panda_joint5] + 1 I_xx[panda_joint4]
      + 0.632 mc_y[panda_joint2] + 1 I_xx[panda_joint3] - 0.239568 m[panda_joint7] - 0.247312 m[panda_joint5] + 1 I_xx[panda_joint2]
      - 0.247312 m[panda_joint6] - 0.099856 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.89922027073498
    delta: -0.024078220967213244
    stderr: 0.06376641280758506
    identified: -1.9232984917021931
    unit: kg m^2
  - name: beta33:I_xz[panda_joint6]
    expression: I_xz[panda_joint6]
    urdf: -0.00010375891721868492
    delta: 0.002487651008458508
    stderr: 0.0015019451762939829
    identified: 0.0023838920912398233
    unit: kg m^2
  - name: beta34:I_yz[panda_joint6]
    expression: I_yz[panda_joint6]
    urdf: 9.3569097314605e-05
    delta: 0.0025354960704124002
    stderr: 0.0016300155193401827
    identified: 0.0026290651677270053
    unit: kg m^2
  - name: beta35:mc_x[panda_joint7]
    expression: mc_x[panda_joint7]
    urdf: 0.0025736053713382055
    delta: -0.0024261198966137178
    stderr: 0.0005249213494128188
    identified: 0.00014748547472448774
    unit: kg m
  - name: beta36:mc_y[panda_joint7]
    expression: mc_y[panda_joint7]
    urdf: 0.002034439958661797
    delta: -0.00129738543838181
    stderr: 0.00041770962608891335
    identified: 0.0007370545202799869
    unit: kg m
  - name: beta37:mc_z[panda_joint7]
    expression: mc_z[panda_joint7] - 1 mc_y[panda_joint6]
    urdf: 0.173804705569
    delta: -0.10720796055073394
    stderr: 0.0005918221004264474
    identified: 0.06659674501826605
    unit: kg m
  - name: beta38:I_xx[panda_joint7]
    expression: I_xx[panda_joint7] + 1 I_zz[panda_joint6] + 0.007744 m[panda_joint7]
    urdf: 0.0550092257891886
    delta: -0.03937986985048079
    stderr: 0.0021555665882616068
    identified: 0.01562935593870781
    unit: kg m^2
  - name: beta39:I_xy[panda_joint7]
    expression: I_xy[panda_joint7]
    urdf: 0.0003913912816842479
    delta: -0.0012334224116152094
    stderr: 0.0009733589137329904
    identified: -0.0008420311299309615
    unit: kg m^2
  - name: beta40:I_yy[panda_joint7]
    expression: I_yy[panda_joint7] + 1 I_zz[panda_joint6] + 0.007744 m[panda_joint7]
    urdf: 0.05258828201066745
    delta: -0.03702454315096475
    stderr: 0.0019975247002922696
    identified: 0.015563738859702705
    unit: kg m^2
  - name: beta41:I_xz[panda_joint7]
    expression: I_xz[panda_joint7]
    urdf: -0.000965305169919112
    delta: -0.0003439016975345428
    stderr: 0.0010428870117453067
    identified: -0.0013092068674536547
    unit: kg m^2
  - name: beta42:I_yz[panda_joint7]
    expression: I_yz[panda_joint7]
    urdf: -0.0012555365982728983
    delta: -0.0001263860988521338
    stderr: 0.001127781333585543
    identified: -0.001381922697125032
    unit: kg m^2
  - name: beta43:I_zz[panda_joint7]
    expression: I_zz[panda_joint7]
    urdf: 0.006684151967360946
    delta: -0.00498114752511161
    stderr: 0.0012753000536490282
    identified: 0.0017030044422493363
    unit: kg m^2
  standard_parameters:
    m[panda_joint1]: 4.970688140531003
    mc_x[panda_joint1]: 4.512986265628807e-05
    mc_y[panda_joint1]: 8.372833798551103e-05
    mc_z[panda_joint1]: -0.23670963042396398
    I_xx[panda_joint1]: 0.7163117394292392
    I_xy[panda_joint1]: -2.871644055738639e-08
    I_yy[panda_joint1]: 0.7163116778797525
    I_xz[panda_joint1]: 8.994744692079285e-05
    I_yz[panda_joint1]: 0.00022848195649617653
    I_zz[panda_joint1]: 8.423825523413975e-08
    m[panda_joint2]: 8.867734133459084
    mc_x[panda_joint2]: 0.029912748044929174
    mc_y[panda_joint2]: -0.4004702547226912
    mc_z[panda_joint2]: -0.04096784817415801
    I_xx[panda_joint2]: 0.03726113606826468
    I_xy[panda_joint2]: -0.005213167058701051
    I_yy[panda_joint2]: 0.02045392359684309
    I_xz[panda_joint2]: -0.009516735575195976
    I_yz[panda_joint2]: -0.010677979744065577
    I_zz[panda_joint2]: 0.03136704879836293
    m[panda_joint3]: 4.5005852397037795
    mc_x[panda_joint3]: 0.11817365353374248
    mc_y[panda_joint3]: 0.030630203979413267
    mc_z[panda_joint3]: -1.0328228054399706
    I_xx[panda_joint3]: 0.24763859141307207
    I_xy[panda_joint3]: 0.002951735369271267
    I_yy[panda_joint3]: 0.27054221866939787
    I_xz[panda_joint3]: 0.012930697781748818
    I_yz[panda_joint3]: 0.009604839137737065
    I_zz[panda_joint3]: 0.02468419957555601
    m[panda_joint4]: 2.844271305244584
    mc_x[panda_joint4]: -0.09163670602687082
    mc_y[panda_joint4]: 0.2779153865743106
    mc_z[panda_joint4]: 0.03585302747814548
    I_xx[panda_joint4]: 0.047514899701558644
    I_xy[panda_joint4]: 0.008026097828311523
    I_yy[panda_joint4]: 0.021113960607602136
    I_xz[panda_joint4]: -0.0012724240270973776
    I_yz[panda_joint4]: -0.010142001006619357
    I_zz[panda_joint4]: 0.03298414232766825
    m[panda_joint5]: 1.3127848353260643
    mc_x[panda_joint5]: 0.0037371726334234513
    mc_y[panda_joint5]: 0.06218227015567791
    mc_z[panda_joint5]: -0.3427100521970364
    I_xx[panda_joint5]: 0.09316451664470507
    I_xy[panda_joint5]: 0.0011292911211537608
    I_yy[panda_joint5]: 0.09211881819857758
    I_xz[panda_joint5]: 0.000508832458872701
    I_yz[panda_joint5]: 0.01647155064828073
    I_zz[panda_joint5]: 0.0061800117813080886
    m[panda_joint6]: 3.297597220934123
    mc_x[panda_joint6]: 0.17659135831524686
    mc_y[panda_joint6]: -0.06522725019295504
    mc_z[panda_joint6]: -0.026011774915200406
    I_xx[panda_joint6]: 0.009459475761196899
    I_xy[panda_joint6]: 0.0030082865871554256
    I_yy[panda_joint6]: 0.01624104318926326
    I_xz[panda_joint6]: 0.0023838920912398237
    I_yz[panda_joint6]: 0.0026290651677270053
    I_zz[panda_joint6]: 0.012437500366869572
    m[panda_joint7]: 0.01877435633398239
    mc_x[panda_joint7]: 0.00014748547472448774
    mc_y[panda_joint7]: 0.0007370545202799869
    mc_z[panda_joint7]: 0.0013694948253110684
    I_xx[panda_joint7]: 0.0030464669563878763
    I_xy[panda_joint7]: -0.0008420311299309615
    I_yy[panda_joint7]: 0.002980849877382768
    I_xz[panda_joint7]: -0.0013092068674536547
    I_yz[panda_joint7]: -0.001381922697125032
    I_zz[panda_joint7]: 0.0017030044422493363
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
    bound: '> 0 (link of joint panda_joint1; without the constraint: smallest eigenvalue -0.0109)'
  - effect: rigid_body_parameters
    joint: 2
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint2; without the constraint: smallest eigenvalue -0.0661)'
  - effect: rigid_body_parameters
    joint: 3
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint3; without the constraint: smallest eigenvalue -0.0762)'
  - effect: rigid_body_parameters
    joint: 4
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint4; without the constraint: smallest eigenvalue -0.0771)'
  - effect: rigid_body_parameters
    joint: 5
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint5; without the constraint: smallest eigenvalue -0.00573)'
  - effect: rigid_body_parameters
    joint: 6
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint6; without the constraint: smallest eigenvalue -0.0202)'
  - effect: rigid_body_parameters
    joint: 7
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint7; without the constraint: smallest eigenvalue -0.00661)'
  lambda: 1.0e-05
  validation: the held-out part of the fitted log
