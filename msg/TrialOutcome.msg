# How a trial ended. Published by the world after the last step of every trial.
builtin_interfaces/Time stamp
uint32 run
uint32 trial
string outcome            # "red", "blue" or "fail"
uint32 steps              # decisions executed
uint16[] final_cells      # in seat order
string reason             # empty on success; why it failed otherwise (e.g. "timeout: grey")
