# One agent's move for one step, answering the WorldState of the same run, trial and step.
uint8 UP=1
uint8 DOWN=2
uint8 LEFT=3
uint8 RIGHT=4
uint8 WAIT=5
builtin_interfaces/Time stamp
string agent              # seat name, e.g. "white"
uint32 run
uint32 trial
uint32 step
uint8 move                # 1..5, see the constants
uint8 predicted_other_move  # the partner's move in the agent's sampled joint action (0 if none)
