# The controller told the truth about tests/identify/user_vessel.yaml (the baseline against which
# the identified model, identified_mppi_example.yaml, is compared; docs/identification.md).
berth_mppi:
  ros__parameters:
    model:
      vessel: {m11: 16.0, m22: 30.0, m33: 2.1, d11: 7.5, d22: 11.0, d33: 1.8, d11q: 3.0, d22q: 6.0, d33q: 0.4}
      thrusters:
        t0: {time_constant: 0.15}
        t1: {time_constant: 0.15}
        t2: {time_constant: 0.15}
        t3: {time_constant: 0.15}
