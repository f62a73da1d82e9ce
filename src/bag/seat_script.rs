//! One recorded participant's actions, to be played again as that participant against a live
//! world (`replay --seat`, decision 0014). Pure: the replay node drives the seat protocol and
//! asks this script for the answer to each state.

use super::read::RawMessage;
use crate::interface::boundary::Session;
use crate::interface::topics::{Topic, TopicIndex};
use crate::interface::{decode, AgentAction, WorldState};
use crate::maze::{Move, Seat};
use crate::protocol::{SeatAction, StepKey, StepState};
use std::collections::btree_map::Entry;
use std::collections::BTreeMap;

/// A recorded move and the partner move the participant predicted with it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Recorded {
    r#move: Move,
    predicted_other: Option<Move>,
}

/// The recorded actions of one seat, by step.
#[derive(Debug, Clone)]
pub struct SeatScript {
    seat: Seat,
    actions: BTreeMap<StepKey, Recorded>,
    /// Recorded actions of this seat that were malformed or conflicting (ignored).
    pub rejected: usize,
    /// Steps where the recorded world applied another move than the first recorded action
    /// (a forged or duplicate action on the wire): the world's move is played.
    pub corrected: usize,
}

impl SeatScript {
    /// The actions of `seat` among `messages`, checked against the recorded `session`. The
    /// world's record decides: the move a recorded world state says the seat made at the step
    /// before wins over the actions on the wire, which anyone can forge. Where no later state
    /// exists (a trial's last step), the first valid action counts, as in the world.
    pub fn from_messages(messages: &[RawMessage], seat: Seat, session: &Session<'_>) -> Self {
        let mut script = Self { seat, actions: BTreeMap::new(), rejected: 0, corrected: 0 };
        let mut topics = TopicIndex::new(session.seats());
        let mut on = |m: &RawMessage, topic: Topic| topics.get(m.topic()) == Some(topic);
        for m in messages.iter().filter(|m| on(m, Topic::Action)) {
            let Ok(wire) = decode::<AgentAction>(&m.data) else {
                script.rejected += 1;
                continue;
            };
            if wire.agent != seat.name() {
                continue;
            }
            let Ok(a) = SeatAction::try_from((&wire, session)) else {
                script.rejected += 1;
                continue;
            };
            let recorded = Recorded { r#move: a.r#move, predicted_other: a.predicted_other };
            match script.actions.entry(a.key) {
                Entry::Vacant(v) => {
                    v.insert(recorded);
                }
                Entry::Occupied(o) if *o.get() != recorded => script.rejected += 1,
                Entry::Occupied(_) => {} // the same action twice
            }
        }
        for m in messages.iter().filter(|m| on(m, Topic::State)) {
            let Some(st) = decode::<WorldState>(&m.data).ok().and_then(|s| StepState::try_from((&s, session)).ok())
            else {
                continue;
            };
            if let Some(executed) = st.last_moves.get(seat.index()).copied().flatten() {
                script.take_world_move(StepKey { trial: st.key.trial, step: st.key.step - 1 }, executed);
            }
        }
        script
    }

    /// The recorded world says `seat` made `executed` at `key`.
    fn take_world_move(&mut self, key: StepKey, executed: Move) {
        let world = Recorded { r#move: executed, predicted_other: None };
        match self.actions.entry(key) {
            Entry::Occupied(o) if o.get().r#move == executed => {}
            Entry::Occupied(mut o) => {
                o.insert(world);
                self.corrected += 1;
            }
            Entry::Vacant(v) => {
                v.insert(world);
                self.corrected += 1;
            }
        }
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

    /// The answer to `state`: the recorded action for its step, or a wait (with `false`) where
    /// nothing was recorded (the recorded trial had ended or timed out there).
    pub fn answer(&self, state: &StepState) -> (SeatAction, bool) {
        let found = self.actions.get(&state.key);
        let r = found.copied().unwrap_or(Recorded { r#move: Move::Wait, predicted_other: None });
        let action =
            SeatAction { seat: self.seat, key: state.key, r#move: r.r#move, predicted_other: r.predicted_other };
        (action, found.is_some())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dyad::Experiment;
    use crate::interface::encode;
    use crate::maze::Cell;
    use crate::protocol::TrialKey;

    fn exp() -> Experiment {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("config/sim2_leader_red.yaml");
        crate::config::load(&path).unwrap().experiment
    }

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

    fn state(run: u32, trial: u32, step: u32) -> StepState {
        StepState {
            key: StepKey { trial: TrialKey::new(run, trial), step },
            cells: vec![Cell::from_index(0); 2],
            observed: vec![Cell::from_index(0); 2],
            last_moves: vec![None; 2],
        }
    }

    fn moved(a: (SeatAction, bool)) -> u8 {
        a.0.r#move.index() as u8 + 1
    }

    #[test]
    fn answers_the_recorded_move_of_its_seat_and_waits_where_nothing_was_recorded() {
        let exp = exp();
        let session = Session::of(&exp);
        let msgs = [
            action("white", (1, 1, 1), 1),
            action("grey", (1, 1, 1), 3),
            action("white", (1, 1, 2), 4),
            action("white", (1, 2, 1), 2),
        ];
        let script = SeatScript::from_messages(&msgs, Seat::White, &session);
        assert_eq!((script.len(), script.rejected), (3, 0));
        let (a, recorded) = script.answer(&state(1, 1, 2));
        assert!(recorded);
        assert_eq!((a.seat, a.r#move, a.predicted_other), (Seat::White, Move::Right, Some(Move::Down)));
        assert_eq!(a.key, state(1, 1, 2).key);
        let grey = SeatScript::from_messages(&msgs, Seat::Grey, &session);
        assert_eq!(moved(grey.answer(&state(1, 1, 1))), 3);
        // The live trial lasts longer than the recorded one: wait in place.
        let (late, recorded) = script.answer(&state(1, 1, 3));
        assert!(!recorded);
        assert_eq!((late.r#move, late.predicted_other), (Move::Wait, None));
    }

    #[test]
    fn malformed_or_conflicting_recorded_actions_are_counted_not_trusted() {
        let exp = exp();
        let session = Session::of(&exp);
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
        let script = SeatScript::from_messages(&msgs, Seat::White, &session);
        assert_eq!(script.rejected, 3);
        assert!(!script.answer(&state(1, 1, 2)).1);
        assert_eq!(moved(script.answer(&state(1, 1, 3))), 1, "the first action counts");
        assert_eq!(moved(script.answer(&state(1, 1, 4))), 1);
    }

    fn world_state(step: u32, white_last: u8) -> RawMessage {
        let s = WorldState {
            run: 1,
            trial: 1,
            step,
            cells: vec![1, 2],
            observed_cells: vec![1, 2],
            last_moves: vec![white_last, 5],
            ..Default::default()
        };
        raw("/world/state", encode(&s).unwrap())
    }

    #[test]
    fn the_recorded_world_decides_which_move_the_seat_made() {
        let exp = exp();
        let session = Session::of(&exp);
        // A forged WAIT for step 1 reached the recorder before the genuine UP; the world
        // applied UP (its state of step 2 says so). Step 2 was recorded only by the world.
        let msgs = [
            action("white", (1, 1, 1), 5),
            action("white", (1, 1, 1), 1),
            world_state(2, 1),
            world_state(3, 4),
            action("white", (1, 1, 3), 2),
        ];
        let script = SeatScript::from_messages(&msgs, Seat::White, &session);
        assert_eq!((script.rejected, script.corrected), (1, 2));
        let moves: Vec<u8> = (1..=3).map(|step| moved(script.answer(&state(1, 1, step)))).collect();
        assert_eq!(moves, [1, 4, 2]);
    }
}
