//! Standard ROS teleop messages as moves (issue 10): `geometry_msgs/Twist` (as
//! `teleop_twist_keyboard` publishes on `cmd_vel`) and `sensor_msgs/Joy` (the `joy` node on
//! `joy`). The mapping, in the maze frame of the poses (x = column, y = −row):
//!
//! | message | up | down | left | right | wait |
//! |---|---|---|---|---|---|
//! | Twist | `linear.x` > 0.5 | `linear.x` < −0.5 | `angular.z` > 0.5 | `angular.z` < −0.5 | all of them within ±0.5 (the keyboard's stop key) |
//! | Joy | `axes[1]` > 0.5 | `axes[1]` < −0.5 | `axes[0]` > 0.5 | `axes[0]` < −0.5 | `buttons[0]` pressed |
//!
//! `teleop_twist_keyboard`'s `i`/`,` drive forward/back and `j`/`l` turn left/right; a joystick's
//! left stick is axes 0 (left positive) and 1 (up positive), as in ROS. A Joy message with the
//! stick at rest and no button is no move (a joystick publishes while idle). Pure: message in,
//! move or why not out.

use super::std_types::{Joy, Twist};
use crate::maze::Move;

const THRESHOLD: f64 = 0.5;

/// The move a Twist asks for; an error names a non-finite or mixed command.
pub fn twist_move(t: &Twist) -> Result<Move, String> {
    let (x, z) = (t.linear.x, t.angular.z);
    if !x.is_finite() || !z.is_finite() {
        return Err(format!("cmd_vel: linear.x = {x}, angular.z = {z}: not finite"));
    }
    match (x > THRESHOLD, x < -THRESHOLD, z > THRESHOLD, z < -THRESHOLD) {
        (true, _, false, false) => Ok(Move::Up),
        (_, true, false, false) => Ok(Move::Down),
        (false, false, true, _) => Ok(Move::Left),
        (false, false, _, true) => Ok(Move::Right),
        (false, false, false, false) => Ok(Move::Wait),
        _ => Err(format!("cmd_vel: linear.x = {x} and angular.z = {z} ask for two moves at once")),
    }
}

/// The move a Joy message asks for, `None` for a joystick at rest.
pub fn joy_move(j: &Joy) -> Result<Option<Move>, String> {
    let axis = |i: usize| j.axes.get(i).copied().map_or(0.0, f64::from);
    let (h, v) = (axis(0), axis(1));
    if !h.is_finite() || !v.is_finite() {
        return Err(format!("joy: axes[0] = {h}, axes[1] = {v}: not finite"));
    }
    let wait = j.buttons.first().is_some_and(|&b| b != 0);
    let stick = match (v > THRESHOLD, v < -THRESHOLD, h > THRESHOLD, h < -THRESHOLD) {
        (true, _, false, false) => Some(Move::Up),
        (_, true, false, false) => Some(Move::Down),
        (false, false, true, _) => Some(Move::Left),
        (false, false, _, true) => Some(Move::Right),
        (false, false, false, false) => None,
        _ => return Err(format!("joy: axes[0] = {h} and axes[1] = {v} ask for two moves at once")),
    };
    match (stick, wait) {
        (Some(_), true) => Err("joy: the stick and the wait button at once".to_string()),
        (Some(m), false) => Ok(Some(m)),
        (None, true) => Ok(Some(Move::Wait)),
        (None, false) => Ok(None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interface::std_types::Point;

    fn twist(x: f64, z: f64) -> Twist {
        Twist { linear: Point { x, y: 0.0, z: 0.0 }, angular: Point { x: 0.0, y: 0.0, z } }
    }

    fn joy(h: f32, v: f32, button: i32) -> Joy {
        Joy { axes: vec![h, v], buttons: vec![button], ..Default::default() }
    }

    #[test]
    fn teleop_messages_map_to_the_documented_moves() {
        assert_eq!(twist_move(&twist(0.5 + 0.1, 0.0)), Ok(Move::Up));
        assert_eq!(twist_move(&twist(-1.0, 0.0)), Ok(Move::Down));
        assert_eq!(twist_move(&twist(0.0, 1.0)), Ok(Move::Left));
        assert_eq!(twist_move(&twist(0.0, -1.0)), Ok(Move::Right));
        assert_eq!(twist_move(&twist(0.0, 0.0)), Ok(Move::Wait));
        assert!(twist_move(&twist(1.0, 1.0)).is_err());
        assert!(twist_move(&twist(f64::NAN, 0.0)).is_err());
        assert_eq!(joy_move(&joy(0.0, 1.0, 0)), Ok(Some(Move::Up)));
        assert_eq!(joy_move(&joy(-1.0, 0.0, 0)), Ok(Some(Move::Right)));
        assert_eq!(joy_move(&joy(0.0, 0.0, 1)), Ok(Some(Move::Wait)));
        assert_eq!(joy_move(&joy(0.1, 0.0, 0)), Ok(None));
        assert!(joy_move(&joy(1.0, 0.0, 1)).is_err());
        assert!(joy_move(&joy(f32::INFINITY, 0.0, 0)).is_err());
    }
}
