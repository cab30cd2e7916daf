# An example of berth_identify output (launch_scripts/identify_vessel.sh --noise --sim-params tests/identify/user_vessel.yaml)
# (docs/identification.md). Load it after the defaults: --params-file <defaults> --params-file <this>.
berth_mppi:
  ros__parameters:
    model:
      vessel:
        m11: 16.0144
        m22: 30.0179
        m33: 2.10968
        d11: 7.49664
        d22: 10.7693
        d33: 1.80212
        d11q: 3.08896
        d22q: 6.30048
        d33q: 0.397756
      thrusters:
        t0:
          time_constant: 0.143629
        t1:
          time_constant: 0.143629
        t2:
          time_constant: 0.143629
        t3:
          time_constant: 0.143629
