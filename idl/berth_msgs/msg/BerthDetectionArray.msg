# Every berth the perception tracks, and the one it chose. Published on /dock/detections once per
# scan in berth survey mode (berths.survey); /dock/detection carries the chosen berth as before.
# Same type as BerthDetectionArray.idl.

std_msgs/Header header       # stamp: the scan's stamp; frame_id: map
BerthDetection[] berths      # confirmed berths, by id
uint32 target_id             # the chosen berth's id, 0: none chosen
string target_rule           # what was asked: nearest_free or B<id>
string target_reason         # why this one (and why the last one was left, if it was)
