berth_fuzz:
  ros__parameters:
    mppi: {samples: 512}
    w: 2.5
    flag: false
    profile: paper
    list: [1, 2, 3]
    any_list: []
