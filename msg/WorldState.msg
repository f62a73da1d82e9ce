# The world at the start of one step: where every agent is and what it did last.
# The world publishes it, then waits for every seated agent's AgentAction of this step.
builtin_interfaces/Time stamp
uint32 run                # 1-based
uint32 trial              # 1-based
uint32 step               # 1-based decision index within the trial (1..horizon)
uint16[] cells            # current cell of every agent, in seat order
uint8[] last_moves        # move each agent executed at the previous step (0 at step 1)
                          # 1 up, 2 down, 3 left, 4 right, 5 wait
