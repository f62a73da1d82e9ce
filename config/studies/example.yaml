# An example study (issue 10): a person in the white seat plays with the model agent in the grey
# seat under four conditions. Run one participant's session with
#   interactive_inference study --config config/studies/example.yaml --participant P01 --out studies
# Keys: README "Run a study". Each condition sets parameters of the experiment file by dotted
# name (as `-p name:=value` would); the condition order is a balanced Latin square row picked
# by the number the participant id ends in (decision 0020).
study: joint_goal_pilot
description: "Who leads: the agent leads to red or to blue, the person leads, nobody knows the goal"
experiment: ../sim2_leader_red.yaml  # the agents' model; relative to this file
person: white                      # the participant's seat; the agent takes the other one
seed: 2026                         # block b of participant n has seed 2026 + 1000·n + b
practice_trials: 2                 # before the first block, off the record
trials_per_block: 8
blocks_per_condition: 1
step_timeout: 20                   # seconds a person has for a move; then the trial fails
pause_between_trials: 2            # seconds a trial's result stays on the page
http_port: 8080                    # the participant page: http://127.0.0.1:8080/
live_view_port: 8765               # the experimenter's Foxglove live view: ws://127.0.0.1:8765
conditions:
  - name: agent_leads_red
    set: {joint_goal: red, grey.role: leader, white.role: follower}
  - name: agent_leads_blue
    set: {joint_goal: blue, grey.role: leader, white.role: follower}
  - name: person_leads_red
    set: {joint_goal: red, white.role: leader, grey.role: follower}
  - name: leaderless
    set: {joint_goal: none, white.role: follower, grey.role: follower}
