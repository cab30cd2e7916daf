berth_perception:
  ros__paramtracker.process_noise_xy ionfal††††zv†††††gate:03.0}
