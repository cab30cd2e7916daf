scenarios:
  front:
    x: [4.0, 8.0]
    y: [-7.0, -3.0]
    psi: [-45.0, 45.0]
