# One berth the perception tracks (an element of BerthDetectionArray). Same type as
# BerthDetection.idl.

uint8 TYPE_SLIP=0
uint8 TYPE_ALONGSIDE=1

uint32 id                    # stable over the episode: B<id> in logs and markers
uint8 type                   # TYPE_SLIP or TYPE_ALONGSIDE
geometry_msgs/Point center   # m, where a vessel berthed in it lies, map
float64 orientation          # rad, heading of a vessel berthed in it, map
geometry_msgs/Point entry    # m, entry point in front of its open face, map
float64 clear_width          # m, between the side walls' inner faces
float64 length               # m, back wall's inner face to the open end
bool occupied                # returns inside it (a moored boat), by majority of recent scans
bool size_measured           # width and length seen from inside (not guessed from an outer face)
bool fits                    # wide and long enough for the vessel with the configured margins
bool seen                    # observed in this scan
uint32 observations          # scans that observed it
float64 age                  # s, since it was last observed
