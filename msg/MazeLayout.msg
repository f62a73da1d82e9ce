# The maze of an experiment: grid, goals, corridor and the agents' starts.
# Published once per run on a latched (transient-local) topic.
# Cells are numbered 1..n column-major over the open cells of the grid (MODEL.md §1.1).
builtin_interfaces/Time stamp
string experiment
uint32 n_rows
uint32 n_cols
string[] rows             # one string per grid row: '.' open, '#' wall
uint16 red_goal           # cell number of the red button
uint16 blue_goal          # cell number of the blue button
uint16[] corridor         # cells that make a path "short" (pragmatic)
string[] agent_names      # seat order, e.g. ["white", "grey"]
uint16[] agent_starts     # start cell per agent, in seat order
