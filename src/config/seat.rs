//! Where each of the daemon's threads runs, read from `[realtime]` in one
//! place: the daemon's components and the robot side of the link place
//! their threads with the same [`Placement`], so a seat cannot be copied
//! out of the spec differently in two places.

use super::RealtimeSpec;
use crate::os::Placement;

/// Which seat of `[realtime]` a thread takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// The fast loop: `fast_core`, `fast_priority` and the timer slack.
    Fast,
    /// The plant (simulated, the link to a robot, or the robot itself):
    /// `plant_core`, `plant_priority` and the timer slack.
    Plant,
    /// The optimizer: `optimizer_core` and `optimizer_priority`; its timer
    /// slack is left as is.
    Optimizer,
    /// A thread off the control path (the reporter, the control socket):
    /// beside the optimizer, on the normal scheduler, slack left as is.
    Background,
}

impl RealtimeSpec {
    /// How the thread `name` (for messages) in `role` is placed: its core
    /// only when `pin`.
    pub fn seat(&self, name: &'static str, role: Role) -> Placement {
        let (core, priority, timer_slack_ns) = match role {
            Role::Fast => (self.fast_core, self.fast_priority, self.timer_slack_ns),
            Role::Plant => (self.plant_core, self.plant_priority, self.timer_slack_ns),
            Role::Optimizer => (self.optimizer_core, self.optimizer_priority, 0),
            Role::Background => (self.optimizer_core, 0, 0),
        };
        Placement {
            name,
            core: self.pin.then_some(core),
            priority,
            timer_slack_ns,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(pin: bool) -> RealtimeSpec {
        RealtimeSpec {
            pin,
            fast_core: 1,
            plant_core: 2,
            optimizer_core: 3,
            fast_priority: 80,
            plant_priority: 70,
            optimizer_priority: 10,
            mlockall: false,
            spin_ns: 0,
            timer_slack_ns: 50_000,
        }
    }

    #[test]
    fn each_role_takes_its_cores_priority_and_slack() {
        let rt = spec(true);
        let seat = |role| {
            let p = rt.seat("t", role);
            (p.core, p.priority, p.timer_slack_ns)
        };
        assert_eq!(seat(Role::Fast), (Some(1), 80, 50_000));
        assert_eq!(seat(Role::Plant), (Some(2), 70, 50_000));
        assert_eq!(seat(Role::Optimizer), (Some(3), 10, 0));
        assert_eq!(seat(Role::Background), (Some(3), 0, 0));
        assert_eq!(rt.seat("robot", Role::Plant).name, "robot");
    }

    #[test]
    fn no_core_without_pin() {
        assert_eq!(spec(false).seat("t", Role::Fast).core, None);
    }
}
