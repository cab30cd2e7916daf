berth_perception:
  ros__parameters:
    detector:
      dbscan: {eps: 0.3}
    tracker: {gate: 3.0}
