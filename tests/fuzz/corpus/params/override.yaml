w=[1, 2]
berth_fuzz:
  ros__parameters:
    name: "x"
