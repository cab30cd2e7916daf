scenarios:
  front:
    x: [8.0, 4.0]
    y: [-7.0, -3.0]
    psi_deg: [-45.0, 45.0]
