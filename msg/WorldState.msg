# The world at the start of one step: where every agent is and what it did last.
# The world publishes it, then waits for every seated agent's AgentAction of this step.
builtin_interfaces/Time stamp
uint32 run                # 1-based
uint32 trial              # 1-based
uint32 step               # 1-based decision index within the trial (1..horizon)
uint16[] cells            # current cell of every agent, in seat order
uint16[] observed_cells   # each agent's own-position observation (a sample of A1 at its cell;
                          # equal to cells except with probability ~2e-6); the exchange hands
                          # the partner's to each agent (MODEL.md §8)
uint8[] last_moves        # move each agent executed at the previous step (0 at step 1)
                          # 1 up, 2 down, 3 left, 4 right, 5 wait
