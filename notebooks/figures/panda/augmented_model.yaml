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
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: -0.16962438165979754
        stderr: 0.023699037436883622
        unit: N m
    flags: []
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.29156562806612524
        stderr: 0.02545197029084792
        unit: N m
    flags: []
  2:panda_joint2:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.24603122108913295
        stderr: 0.03327841374315301
        unit: N m
    flags: []
  3:panda_joint3:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.23748418357520754
        stderr: 0.025993992441498377
        unit: N m
    flags: []
  - effect: torque_offset
    meaning: constant torque offset (sensor bias or asymmetric friction)
    hyper: {}
    parameters:
      tau_0:
        value: 0.0799539588280203
        stderr: 0.0326433222026338
        unit: N m
    flags: []
  4:panda_joint4:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.5714960197640807
        stderr: 0.02652655141488992
        unit: N m
    flags: []
  5:panda_joint5:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.2868045251185819
        stderr: 0.009042034795502585
        unit: N m
    flags: []
  - effect: viscous_friction
    meaning: 'viscous friction F_v dq (same column as rotor/actuator damping: identified together)'
    hyper: {}
    parameters:
      F_v:
        value: 0.05601590657460634
        stderr: 0.01219976256171687
        unit: N m s/rad
    flags: []
  - effect: torque_gain
    meaning: torque constant / gear-ratio error, residual proportional to the nominal model torque
    hyper: {}
    parameters:
      g:
        value: -0.060426123834259236
        stderr: 0.00766062693258595
        unit: '1'
    flags: []
  - effect: position_ripple
    meaning: position ripple of period 2.094 rad (cogging / transmission)
    hyper:
      period_rad: 2.0943951023931953
    parameters:
      a_sin:
        value: 0.04792740369019935
        stderr: 0.008428056077749557
        unit: N m
      b_cos:
        value: -0.000500448224439101
        stderr: 0.007401400013212414
        unit: N m
    flags: []
  6:panda_joint6:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.15552145183283786
        stderr: 0.0029196370588151963
        unit: N m
    flags: []
  - effect: position_spring
    meaning: spring torque proportional to the joint position, k q (cable harness, compensation spring)
    hyper: {}
    parameters:
      k:
        value: 0.04074462851692167
        stderr: 0.0014711263226227641
        unit: N m/rad
    flags: []
  7:panda_joint7:
  - effect: coulomb_friction
    meaning: dry friction of the joint/transmission, F_c tanh(dq/0.02 rad/s)
    hyper:
      eps_rad_s: 0.02
    parameters:
      F_c:
        value: 0.2380195674252635
        stderr: 0.005411666164438803
        unit: N m
    flags: []
  - effect: viscous_friction
    meaning: 'viscous friction F_v dq (same column as rotor/actuator damping: identified together)'
    hyper: {}
    parameters:
      F_v:
        value: 0.03846657185429761
        stderr: 0.006151284331691313
        unit: N m s/rad
    flags: []
  - effect: position_ripple
    meaning: position ripple of period 1.571 rad (cogging / transmission)
    hyper:
      period_rad: 1.5707963267948966
    parameters:
      a_sin:
        value: 0.007871263052039766
        stderr: 0.004297689952040302
        unit: N m
      b_cos:
        value: 0.02483465661905204
        stderr: 0.004108369818198403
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
    delta: -0.00614565652557169
    stderr: 0.025175421161468443
    identified: 0.031191791963834488
    unit: kg m^2
  - name: beta02:mc_x[panda_joint2]
    expression: mc_x[panda_joint2]
    urdf: -0.002031994566
    delta: 0.023228131995031483
    stderr: 0.006434201124236584
    identified: 0.021196137429031484
    unit: kg m
  - name: beta03:I_xy[panda_joint2]
    expression: I_xy[panda_joint2]
    urdf: -0.00398335888393552
    delta: -1.889097206606519e-05
    stderr: 0.024401281870503996
    identified: -0.004002249856001585
    unit: kg m^2
  - name: beta04:I_xz[panda_joint2]
    expression: I_xz[panda_joint2]
    urdf: 0.01026110182100817
    delta: -8.874754228576048e-05
    stderr: 0.029419548698621515
    identified: 0.01017235427872241
    unit: kg m^2
  - name: beta05:I_yz[panda_joint2]
    expression: I_yz[panda_joint2]
    urdf: 0.0007689361029464
    delta: -0.00017175182506330147
    stderr: 0.019523918883697918
    identified: 0.0005971842778830985
    unit: kg m^2
  - name: beta06:I_zz[panda_joint2]
    expression: I_zz[panda_joint2] + 1 I_yy[panda_joint2] - 1 I_xx[panda_joint2]
    urdf: 0.046155764989863596
    delta: -0.0002776489424895642
    stderr: 0.06461021453803655
    identified: 0.04587811604737403
    unit: kg m^2
  - name: beta07:mc_x[panda_joint3]
    expression: mc_x[panda_joint3] + 0.0825 m[panda_joint7] + 0.0825 m[panda_joint5] + 0.0825 m[panda_joint6] + 0.0825 m[panda_joint4]
    urdf: 0.7468579598719998
    delta: -0.010436168472502139
    stderr: 0.007861489589450587
    identified: 0.7364217913994976
    unit: kg m
  - name: beta08:mc_z[panda_joint3]
    expression: mc_z[panda_joint3] - 1 mc_y[panda_joint2] + 0.316 m[panda_joint7] + 0.316 m[panda_joint5] + 0.316 m[panda_joint6]
      + 0.316 m[panda_joint4] + 0.316 m[panda_joint3]
    urdf: 3.344500043512002
    delta: -0.21699473821877438
    stderr: 0.011223432066480984
    identified: 3.127505305293228
    unit: kg m
  - name: beta09:I_xy[panda_joint3]
    expression: I_xy[panda_joint3] + 0.0825 mc_y[panda_joint3]
    urdf: 0.002206822906484258
    delta: 0.00035502540422693347
    stderr: 0.019938815015623862
    identified: 0.0025618483107111914
    unit: kg m^2
  - name: beta10:I_yy[panda_joint3]
    expression: I_yy[panda_joint3] - 1 I_yy[panda_joint2] + 0.632 mc_y[panda_joint2] - 0.0930497 m[panda_joint7] - 0.0930497
      m[panda_joint5] + 1 I_xx[panda_joint2] - 0.0930497 m[panda_joint6] - 0.0930497 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.0430374277361067
    delta: 0.002626723647283652
    stderr: 0.0601899797264393
    identified: -1.040410704088823
    unit: kg m^2
  - name: beta11:I_xz[panda_joint3]
    expression: I_xz[panda_joint3]
    urdf: -0.005487648106562255
    delta: 0.006450256161820738
    stderr: 0.015399229204948236
    identified: 0.0009626080552584829
    unit: kg m^2
  - name: beta12:I_yz[panda_joint3]
    expression: I_yz[panda_joint3]
    urdf: -0.0043772571218395825
    delta: 0.009760964745878327
    stderr: 0.016833630116133737
    identified: 0.005383707624038744
    unit: kg m^2
  - name: beta13:I_zz[panda_joint3]
    expression: I_zz[panda_joint3] + 1 I_yy[panda_joint2] - 0.632 mc_y[panda_joint2] - 1 I_xx[panda_joint3] + 0.106662 m[panda_joint7]
      + 0.106662 m[panda_joint5] - 1 I_xx[panda_joint2] + 0.106662 m[panda_joint6] + 0.106662 m[panda_joint4] + 0.099856 m[panda_joint3]
    urdf: 1.1662422697891626
    delta: -0.0037007898564037542
    stderr: 0.06121047993989408
    identified: 1.162541479932759
    unit: kg m^2
  - name: beta14:mc_x[panda_joint4]
    expression: mc_x[panda_joint4] - 0.0825 m[panda_joint7] - 0.0825 m[panda_joint5] - 0.0825 m[panda_joint6]
    urdf: -0.5527802746499995
    delta: 0.07889597749816935
    stderr: 0.0058876163233461
    identified: -0.4738842971518301
    unit: kg m
  - name: beta15:mc_z[panda_joint4]
    expression: mc_z[panda_joint4] - 1 mc_y[panda_joint3]
    urdf: -0.028227094878000028
    delta: 0.023253175258263346
    stderr: 0.007136636466460029
    identified: -0.004973919619736682
    unit: kg m
  - name: beta16:I_xy[panda_joint4]
    expression: I_xy[panda_joint4] - 0.0825 mc_y[panda_joint4]
    urdf: -0.003192320486786738
    delta: -0.005522879264111546
    stderr: 0.007296394311808317
    identified: -0.008715199750898284
    unit: kg m^2
  - name: beta17:I_yy[panda_joint4]
    expression: I_yy[panda_joint4] - 1 I_yy[panda_joint2] + 0.632 mc_y[panda_joint2] + 1 I_xx[panda_joint3] - 0.0930498 m[panda_joint7]
      - 0.0930497 m[panda_joint5] + 1 I_xx[panda_joint2] - 0.0930497 m[panda_joint6] - 0.099856 m[panda_joint4] - 0.099856
      m[panda_joint3]
    urdf: -1.0314415636409413
    delta: -0.014600969204851062
    stderr: 0.06126576718535021
    identified: -1.0460425328457923
    unit: kg m^2
  - name: beta18:I_xz[panda_joint4]
    expression: I_xz[panda_joint4]
    urdf: 0.003905355026276097
    delta: -0.002768904324669896
    stderr: 0.010360122915525538
    identified: 0.0011364507016062009
    unit: kg m^2
  - name: beta19:I_yz[panda_joint4]
    expression: I_yz[panda_joint4]
    urdf: -0.0016444875773692635
    delta: -0.00516784073889315
    stderr: 0.010620772687530899
    identified: -0.006812328316262413
    unit: kg m^2
  - name: beta20:I_zz[panda_joint4]
    expression: I_zz[panda_joint4] + 1 I_yy[panda_joint2] - 1 I_xx[panda_joint4] - 0.632 mc_y[panda_joint2] - 1 I_xx[panda_joint3]
      + 0.106662 m[panda_joint7] + 0.106662 m[panda_joint5] - 1 I_xx[panda_joint2] + 0.106662 m[panda_joint6] + 0.099856 m[panda_joint4]
      + 0.099856 m[panda_joint3]
    urdf: 1.133481835954572
    delta: -0.018921266230927068
    stderr: 0.06454203443396903
    identified: 1.114560569723645
    unit: kg m^2
  - name: beta21:mc_x[panda_joint5]
    expression: mc_x[panda_joint5]
    urdf: -0.014653732538
    delta: 0.018530514474517708
    stderr: 0.0011032434005920477
    identified: 0.003876781936517708
    unit: kg m
  - name: beta22:mc_z[panda_joint5]
    expression: mc_z[panda_joint5] + 1 mc_y[panda_joint4] + 0.384 m[panda_joint7] + 0.384 m[panda_joint5] + 0.384 m[panda_joint6]
    urdf: 2.012523553603
    delta: -0.2981334643169652
    stderr: 0.0028617839416582515
    identified: 1.7143900892860349
    unit: kg m
  - name: beta23:I_xy[panda_joint5]
    expression: I_xy[panda_joint5]
    urdf: -0.0015152444733270301
    delta: 0.0020447312768290303
    stderr: 0.0028027703246465206
    identified: 0.0005294868035020002
    unit: kg m^2
  - name: beta24:I_yy[panda_joint5]
    expression: I_yy[panda_joint5] - 1 I_yy[panda_joint2] - 0.768 mc_y[panda_joint4] + 1 I_xx[panda_joint4] + 0.632 mc_y[panda_joint2]
      + 1 I_xx[panda_joint3] - 0.247312 m[panda_joint7] - 0.247312 m[panda_joint5] + 1 I_xx[panda_joint2] - 0.247312 m[panda_joint6]
      - 0.099856 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.929336557868861
    delta: 0.0750655687067311
    stderr: 0.06241592262463398
    identified: -1.8542709891621298
    unit: kg m^2
  - name: beta25:I_xz[panda_joint5]
    expression: I_xz[panda_joint5]
    urdf: -0.004600245517563105
    delta: 0.003829092237835871
    stderr: 0.0023883808683015342
    identified: -0.0007711532797272345
    unit: kg m^2
  - name: beta26:I_yz[panda_joint5]
    expression: I_yz[panda_joint5]
    urdf: 0.0021640520520981297
    delta: 0.006210855353665319
    stderr: 0.0032904303682683776
    identified: 0.008374907405763448
    unit: kg m^2
  - name: beta27:I_zz[panda_joint5]
    expression: I_zz[panda_joint5] + 1 I_yy[panda_joint2] + 0.768 mc_y[panda_joint4] - 1 I_xx[panda_joint5] - 1 I_xx[panda_joint4]
      - 0.632 mc_y[panda_joint2] - 1 I_xx[panda_joint3] + 0.247312 m[panda_joint7] + 0.247312 m[panda_joint5] - 1 I_xx[panda_joint2]
      + 0.247312 m[panda_joint6] + 0.099856 m[panda_joint4] + 0.099856 m[panda_joint3]
    urdf: 1.9322388699989155
    delta: -0.07587429633791566
    stderr: 0.0627522217075553
    identified: 1.8563645736609997
    unit: kg m^2
  - name: beta28:mc_x[panda_joint6]
    expression: mc_x[panda_joint6] + 0.088 m[panda_joint7]
    urdf: 0.23184755269499996
    delta: -0.055561031562538846
    stderr: 0.0007017994046654717
    identified: 0.17628652113246113
    unit: kg m
  - name: beta29:mc_z[panda_joint6]
    expression: mc_z[panda_joint6] - 1 mc_y[panda_joint5]
    urdf: -0.067870631425
    delta: -0.02008292066525788
    stderr: 0.0008875268567991273
    identified: -0.08795355209025787
    unit: kg m
  - name: beta30:I_xx[panda_joint6]
    expression: I_xx[panda_joint6] - 1 I_yy[panda_joint2] - 1 I_zz[panda_joint6] - 0.768 mc_y[panda_joint4] + 1 I_xx[panda_joint5]
      + 1 I_xx[panda_joint4] + 0.632 mc_y[panda_joint2] + 1 I_xx[panda_joint3] - 0.255056 m[panda_joint7] - 0.247312 m[panda_joint5]
      + 1 I_xx[panda_joint2] - 0.247312 m[panda_joint6] - 0.099856 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.942264781476155
    delta: 0.08456990030254011
    stderr: 0.06285116870019164
    identified: -1.8576948811736147
    unit: kg m^2
  - name: beta31:I_xy[panda_joint6]
    expression: I_xy[panda_joint6] + 0.088 mc_y[panda_joint6]
    urdf: -0.0005462437073966834
    delta: 0.00039695637343102185
    stderr: 0.0013228736746199999
    identified: -0.00014928733396566156
    unit: kg m^2
  - name: beta32:I_yy[panda_joint6]
    expression: I_yy[panda_joint6] - 1 I_yy[panda_joint2] - 0.768 mc_y[panda_joint4] + 1 I_xx[panda_joint5] + 1 I_xx[panda_joint4]
      + 0.632 mc_y[panda_joint2] + 1 I_xx[panda_joint3] - 0.239568 m[panda_joint7] - 0.247312 m[panda_joint5] + 1 I_xx[panda_joint2]
      - 0.247312 m[panda_joint6] - 0.099856 m[panda_joint4] - 0.099856 m[panda_joint3]
    urdf: -1.8992202707349797
    delta: 0.06644026605210904
    stderr: 0.06287724003703325
    identified: -1.8327800046828706
    unit: kg m^2
  - name: beta33:I_xz[panda_joint6]
    expression: I_xz[panda_joint6]
    urdf: -0.00010375891721868492
    delta: 0.00013012082158577902
    stderr: 0.0013765254956726958
    identified: 2.6361904367094098e-05
    unit: kg m^2
  - name: beta34:I_yz[panda_joint6]
    expression: I_yz[panda_joint6]
    urdf: 9.3569097314605e-05
    delta: 0.0036290014318934947
    stderr: 0.0015198463836631941
    identified: 0.0037225705292081
    unit: kg m^2
  - name: beta35:mc_x[panda_joint7]
    expression: mc_x[panda_joint7]
    urdf: 0.0025736053713382055
    delta: -0.0026747910067398102
    stderr: 0.000525701238862489
    identified: -0.00010118563540160476
    unit: kg m
  - name: beta36:mc_y[panda_joint7]
    expression: mc_y[panda_joint7]
    urdf: 0.002034439958661797
    delta: -0.0012933603288224223
    stderr: 0.0004388046551856427
    identified: 0.0007410796298393746
    unit: kg m
  - name: beta37:mc_z[panda_joint7]
    expression: mc_z[panda_joint7] - 1 mc_y[panda_joint6]
    urdf: 0.17380470556900002
    delta: -0.10849811586533857
    stderr: 0.0005279797786474158
    identified: 0.06530658970366145
    unit: kg m
  - name: beta38:I_xx[panda_joint7]
    expression: I_xx[panda_joint7] + 1 I_zz[panda_joint6] + 0.007744 m[panda_joint7]
    urdf: 0.05500922578918857
    delta: -0.03552750074670975
    stderr: 0.002025715483547643
    identified: 0.019481725042478817
    unit: kg m^2
  - name: beta39:I_xy[panda_joint7]
    expression: I_xy[panda_joint7]
    urdf: 0.0003913912816842479
    delta: -0.001191403006599644
    stderr: 0.0009444148581109618
    identified: -0.000800011724915396
    unit: kg m^2
  - name: beta40:I_yy[panda_joint7]
    expression: I_yy[panda_joint7] + 1 I_zz[panda_joint6] + 0.007744 m[panda_joint7]
    urdf: 0.05258828201066745
    delta: -0.03256397613459023
    stderr: 0.0018323452639122625
    identified: 0.020024305876077224
    unit: kg m^2
  - name: beta41:I_xz[panda_joint7]
    expression: I_xz[panda_joint7]
    urdf: -0.000965305169919112
    delta: -0.000583256560440826
    stderr: 0.0010590496253049992
    identified: -0.001548561730359938
    unit: kg m^2
  - name: beta42:I_yz[panda_joint7]
    expression: I_yz[panda_joint7]
    urdf: -0.0012555365982728983
    delta: 0.00010961702989892958
    stderr: 0.0011860252160635785
    identified: -0.0011459195683739686
    unit: kg m^2
  - name: beta43:I_zz[panda_joint7]
    expression: I_zz[panda_joint7]
    urdf: 0.006684151967360946
    delta: -0.004992673774472908
    stderr: 0.0013354097350306523
    identified: 0.0016914781928880377
    unit: kg m^2
  standard_parameters:
    m[panda_joint1]: 4.970691265318979
    mc_x[panda_joint1]: 0.019259893363050083
    mc_y[panda_joint1]: 0.010218584937860311
    mc_z[panda_joint1]: -0.23670738348973666
    I_xx[panda_joint1]: 0.7150581816424214
    I_xy[panda_joint1]: -0.00019481262232727724
    I_yy[panda_joint1]: 0.7175622584734176
    I_xz[panda_joint1]: 0.007688791189454116
    I_yz[panda_joint1]: 0.01961847314880208
    I_zz[panda_joint1]: 0.003588154735297131
    m[panda_joint2]: 4.9015536762855
    mc_x[panda_joint2]: 0.021196137429031484
    mc_y[panda_joint2]: -0.20622298611352508
    mc_z[panda_joint2]: -0.03678638437553476
    I_xx[panda_joint2]: 0.014389323795691515
    I_xy[panda_joint2]: -0.004002249856001585
    I_yy[panda_joint2]: 0.02760363722853736
    I_xz[panda_joint2]: 0.01017235427872241
    I_yz[panda_joint2]: 0.0005971842778830985
    I_zz[panda_joint2]: 0.0326638026145282
    m[panda_joint3]: 2.437581688781313
    mc_x[panda_joint3]: 0.02844267564539507
    mc_y[panda_joint3]: -0.012736358889610694
    mc_z[panda_joint3]: -0.5607680469393941
    I_xx[panda_joint3]: 0.1476260434998976
    I_xy[panda_joint3]: 0.0036125979191040745
    I_yy[panda_joint3]: 0.14505617521169023
    I_xz[panda_joint3]: 0.0009626080552584829
    I_yz[panda_joint3]: 0.005383707624038744
    I_zz[panda_joint3]: 0.007884090032715627
    m[panda_joint4]: 3.9094818300009604
    mc_x[panda_joint4]: -0.08843743237280727
    mc_y[panda_joint4]: 0.17994664778986474
    mc_z[panda_joint4]: -0.01771027850934738
    I_xx[panda_joint4]: 0.03352164848039095
    I_xy[panda_joint4]: 0.006130398691765605
    I_yy[panda_joint4]: 0.0184072136602679
    I_xz[panda_joint4]: 0.0011364507016062004
    I_yz[panda_joint4]: -0.006812328316262413
    I_zz[panda_joint4]: 0.020033739009436946
    m[panda_joint5]: 2.0428457334776136
    mc_x[panda_joint5]: 0.003876781936517708
    mc_y[panda_joint5]: 0.05974429313708343
    mc_z[panda_joint5]: -0.2596365109298303
    I_xx[panda_joint5]: 0.03668026619564718
    I_xy[panda_joint5]: 0.0005294868035020006
    I_yy[panda_joint5]: 0.035582202442007986
    I_xz[panda_joint5]: -0.0007711532797272345
    I_yz[panda_joint5]: 0.008374907405763448
    I_zz[panda_joint5]: 0.003191648252508248
    m[panda_joint6]: 2.183148899074885
    mc_x[panda_joint6]: 0.13703072636612257
    mc_y[panda_joint6]: -0.045243531953628784
    mc_z[panda_joint6]: -0.028209258953174447
    I_xx[panda_joint6]: 0.011323489634845363
    I_xy[panda_joint6]: 0.003832143477953668
    I_yy[panda_joint6]: 0.01693841078618292
    I_xz[panda_joint6]: 2.6361904367094098e-05
    I_yz[panda_joint6]: 0.0037225705292081
    I_zz[panda_joint6]: 0.012390935460530965
    m[panda_joint7]: 0.446088576890211
    mc_x[panda_joint7]: -0.00010118563540160476
    mc_y[panda_joint7]: 0.0007410796298393746
    mc_z[panda_joint7]: 0.02006305775003267
    I_xx[panda_joint7]: 0.0036362796425100444
    I_xy[panda_joint7]: -0.000800011724915396
    I_yy[panda_joint7]: 0.004178860476108416
    I_xz[panda_joint7]: -0.001548561730359938
    I_yz[panda_joint7]: -0.0011459195683739686
    I_zz[panda_joint7]: 0.0016914781928880369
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
    bound: '> 0 (link of joint panda_joint1; without the constraint: smallest eigenvalue -0.000381)'
  - effect: rigid_body_parameters
    joint: 2
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint2; without the constraint: smallest eigenvalue -0.000836)'
  - effect: rigid_body_parameters
    joint: 3
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint3; without the constraint: smallest eigenvalue -0.0135)'
  - effect: rigid_body_parameters
    joint: 4
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint4; without the constraint: smallest eigenvalue -0.0171)'
  - effect: rigid_body_parameters
    joint: 5
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint5; without the constraint: smallest eigenvalue 0.00157)'
  - effect: rigid_body_parameters
    joint: 6
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint6; without the constraint: smallest eigenvalue -0.0145)'
  - effect: rigid_body_parameters
    joint: 7
    parameter: pseudo_inertia
    bound: '> 0 (link of joint panda_joint7; without the constraint: smallest eigenvalue -0.00399)'
  lambda: 0.01
  validation: the held-out part of the fitted log
