//! One recorded participant's actions, to be played again as that participant against a live
//! world (`replay --seat`, decision 0014). Pure: the replay node only feeds world states in and
//! publishes the answers.

use super::read::RawMessage;
use crate::interface::{decode, AgentAction, Time, WorldState};
use crate::maze::{Move, Seat};
use std::collections::BTreeMap;

/// A recorded move and the partner move the participant predicted with it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Recorded {
    r#move: u8,
    predicted_other_move: u8,
}

/// The recorded actions of one seat, by (run, trial, step).
#[derive(Debug, Clone)]
pub struct SeatScript {
    seat: Seat,
    actions: BTreeMap<(u32, u32, u32), Recorded>,
    /// Recorded actions of this seat that were malformed or conflicting (ignored).
    pub rejected: usize,
    /// Steps where the recorded world applied another move than the first recorded action
    /// (a forged or duplicate action on the wire): the world's move is played.
    pub corrected: usize,
}

/// What the script answered for one world state.
#[derive(Debug, Clone, PartialEq)]
pub struct Answer {
    /// The action to publish.
    pub action: AgentAction,
    /// False when nothing was recorded for this step (the recorded trial had ended or timed
    /// out there): the participant then waits.
    pub recorded: bool,
}

impl SeatScript {
    /// The actions of `seat` among `messages` (topic `…/agents/action`). The world's record
    /// decides: the move a recorded `WorldState` says the seat made at the step before wins
    /// over the actions on the wire, which anyone can forge. Where no later state exists (a
    /// trial's last step), the first valid action counts, as in the world.
    pub fn from_messages(messages: &[RawMessage], seat: Seat) -> Self {
        let mut actions = BTreeMap::new();
        let mut rejected = 0;
        for m in messages.iter().filter(|m| m.topic().ends_with("agents/action")) {
            let Ok(a) = decode::<AgentAction>(&m.data) else {
                rejected += 1;
                continue;
            };
            if a.agent != seat.name() {
                continue;
            }
            let valid = a.validate_moves().is_ok() && a.run >= 1 && a.trial >= 1 && a.step >= 1;
            let recorded = Recorded { r#move: a.r#move, predicted_other_move: a.predicted_other_move };
            if !valid {
                rejected += 1;
                continue;
            }
            match actions.entry((a.run, a.trial, a.step)) {
                std::collections::btree_map::Entry::Vacant(v) => {
                    v.insert(recorded);
                }
                std::collections::btree_map::Entry::Occupied(o) if *o.get() != recorded => rejected += 1,
                std::collections::btree_map::Entry::Occupied(_) => {} // the same action twice
            }
        }
        let mut corrected = 0;
        for m in messages.iter().filter(|m| m.topic().ends_with("world/state")) {
            let Ok(st) = decode::<WorldState>(&m.data) else { continue };
            let Some(&executed) = st.last_moves.get(seat.index()) else { continue };
            if st.step < 2 || !(1..=5).contains(&executed) || st.last_moves.len() != Seat::BOTH.len() {
                continue;
            }
            let key = (st.run, st.trial, st.step - 1);
            match actions.get_mut(&key) {
                Some(r) if r.r#move == executed => {}
                Some(r) => {
                    *r = Recorded { r#move: executed, predicted_other_move: 0 };
                    corrected += 1;
                }
                None => {
                    actions.insert(key, Recorded { r#move: executed, predicted_other_move: 0 });
                    corrected += 1;
                }
            }
        }
        Self { seat, actions, rejected, corrected }
    }

    /// The seat played.
    pub fn seat(&self) -> Seat {
        self.seat
    }

    /// Recorded actions.
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// No action of this seat was recorded.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }

    /// The answer to `state`: the recorded action for its run, trial and step, or a wait.
    pub fn answer(&self, state: &WorldState, stamp: Time) -> Answer {
        let wait = Recorded { r#move: Move::Wait.index() as u8 + 1, predicted_other_move: 0 };
        let found = self.actions.get(&(state.run, state.trial, state.step));
        let r = found.copied().unwrap_or(wait);
        let action = AgentAction {
            stamp,
            agent: self.seat.name().to_string(),
            run: state.run,
            trial: state.trial,
            step: state.step,
            r#move: r.r#move,
            predicted_other_move: r.predicted_other_move,
        };
        Answer { action, recorded: found.is_some() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::encode;

    fn raw(topic: &str, data: Vec<u8>) -> RawMessage {
        let channel = std::sync::Arc::new(crate::bag::read::ChannelInfo { topic: topic.into(), ..Default::default() });
        RawMessage { channel, log_time: 0, data }
    }

    fn action(agent: &str, (run, trial, step): (u32, u32, u32), mv: u8) -> RawMessage {
        let a = AgentAction {
            agent: agent.into(),
            run,
            trial,
            step,
            r#move: mv,
            predicted_other_move: 2,
            ..Default::default()
        };
        raw("/agents/action", encode(&a).unwrap())
    }

    fn state(run: u32, trial: u32, step: u32) -> WorldState {
        WorldState {
            run,
            trial,
            step,
            cells: vec![1, 2],
            observed_cells: vec![1, 2],
            last_moves: vec![0, 0],
            ..Default::default()
        }
    }

    #[test]
    fn answers_the_recorded_move_of_its_seat_and_waits_where_nothing_was_recorded() {
        let msgs = [
            action("white", (1, 1, 1), 1),
            action("grey", (1, 1, 1), 3),
            action("white", (1, 1, 2), 4),
            action("white", (1, 2, 1), 2),
        ];
        let script = SeatScript::from_messages(&msgs, Seat::White);
        assert_eq!((script.len(), script.rejected), (3, 0));
        let a = script.answer(&state(1, 1, 2), Time::default());
        assert!(a.recorded);
        assert_eq!((a.action.agent.as_str(), a.action.r#move, a.action.predicted_other_move), ("white", 4, 2));
        assert_eq!((a.action.run, a.action.trial, a.action.step), (1, 1, 2));
        let grey = SeatScript::from_messages(&msgs, Seat::Grey);
        assert_eq!(grey.answer(&state(1, 1, 1), Time::default()).action.r#move, 3);
        // The live trial lasts longer than the recorded one: wait in place.
        let late = script.answer(&state(1, 1, 3), Time::default());
        assert!(!late.recorded);
        assert_eq!((late.action.r#move, late.action.predicted_other_move), (5, 0));
    }

    #[test]
    fn malformed_or_conflicting_recorded_actions_are_counted_not_trusted() {
        let mut garbage = action("white", (1, 1, 1), 1);
        garbage.data.truncate(6);
        let msgs = [
            garbage,
            action("white", (1, 1, 2), 9),
            action("white", (1, 1, 3), 1),
            action("white", (1, 1, 3), 2),
            action("white", (1, 1, 4), 1),
            action("white", (1, 1, 4), 1),
        ];
        let script = SeatScript::from_messages(&msgs, Seat::White);
        assert_eq!(script.rejected, 3);
        assert!(!script.answer(&state(1, 1, 2), Time::default()).recorded);
        assert_eq!(script.answer(&state(1, 1, 3), Time::default()).action.r#move, 1, "the first action counts");
        assert_eq!(script.answer(&state(1, 1, 4), Time::default()).action.r#move, 1);
    }

    fn world_state(step: u32, white_last: u8) -> RawMessage {
        let s = WorldState { last_moves: vec![white_last, 5], ..state(1, 1, step) };
        raw("/world/state", encode(&s).unwrap())
    }

    #[test]
    fn the_recorded_world_decides_which_move_the_seat_made() {
        // A forged WAIT for step 1 reached the recorder before the genuine UP; the world
        // applied UP (its state of step 2 says so). Step 2 was recorded only by the world.
        let msgs = [
            action("white", (1, 1, 1), 5),
            action("white", (1, 1, 1), 1),
            world_state(2, 1),
            world_state(3, 4),
            action("white", (1, 1, 3), 2),
        ];
        let script = SeatScript::from_messages(&msgs, Seat::White);
        assert_eq!((script.rejected, script.corrected), (1, 2));
        let moves: Vec<u8> =
            (1..=3).map(|step| script.answer(&state(1, 1, step), Time::default()).action.r#move).collect();
        assert_eq!(moves, [1, 4, 2]);
    }
}
