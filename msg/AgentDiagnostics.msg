# What an active-inference agent computed at one step (MODEL.md §7.2).
builtin_interfaces/Time stamp
string agent
uint32 run
uint32 trial
uint32 step
string goal                  # the goal its model uses this trial: "red" or "blue"
float64[4] trial_prior       # the trial's prior context belief d2 (BB, BR, RB, RR)
float64[4] context_belief    # posterior over (BB, BR, RB, RR), agent-relative (own goal first)
float64 precision            # gamma after the precision iterations
uint16[] allowed_policies    # original policy numbers (1..25 for the paper's library)
float64[] policy_values      # G = -EFE per allowed policy
float64[] policy_risk        # risk part per allowed policy
float64[] policy_ambiguity   # ambiguity part per allowed policy
float64[] policy_posterior   # pi per allowed policy
float64[25] action_marginal  # P(u) over joint actions u = 5*(own-1) + other
uint8 joint_action           # sampled joint action, 1..25
