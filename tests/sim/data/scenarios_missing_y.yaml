scenarios:
  side:
    x: [8.0, 12.0]
    psi_deg: [-90.0, 0.0]
