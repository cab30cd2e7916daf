# A vessel that is not Berth's default, for the identification tests: heavier, more damped, with
# quadratic damping and a slower thruster lag (the thruster geometry is the default layout).
berth_sim:
  ros__parameters:
    vessel:
      m11: 16.0
      m22: 30.0
      m33: 2.1
      d11: 7.5
      d22: 11.0
      d33: 1.8
      d11q: 3.0
      d22q: 6.0
      d33q: 0.4
    thrusters:
      t0: {time_constant: 0.15}
      t1: {time_constant: 0.15}
      t2: {time_constant: 0.15}
      t3: {time_constant: 0.15}
