# The robohop_navigator's state after each frame (and on safety stops).
# header.stamp is the stamp of the image it answers (or of the timeout check).
Header header
string state            # lost track hop search move done failed stopped idle timeout
string reason           # why the command is zero: none, no goal, goal reached, unreachable, lost too long, search exhausted, stopped, no map, no image for X s
int32 localized_frame   # map frame localized in (-1 none)
int32 localized_session # its session, an index into the map's sessions (-1 none; 0 on a one-session map)
string localized_session_id    # that session's stable id ("" for a map written before sessions)
string localized_session_name  # and its name (a merged map: the input it came from)
int32 matches           # segments matched to map nodes
int32 path_length       # hops to the goal left (-1 unknown)
uint64 step             # frames since the goal was set
bool final              # the command stays zero until a new goal
float64 step_time       # the Navigator's own time for this frame (s)
float64 v               # the command published (m/s)
float64 omega           # (rad/s)
string map              # the map file in use
uint32[] goals          # goal node ids
