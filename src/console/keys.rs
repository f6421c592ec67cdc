//! The key map. Read at the start of every frame, before any widget, and consumed, so a focused
//! button or text field never takes them: Space and Esc abort-and-hold (always live), 1-9 preview
//! the shot with that number, Enter flies the preview, L switches live shots on and off.

use egui::{Key, Modifiers};

/// What the keys pressed this frame ask for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct KeyActions {
    pub abort: bool,
    pub fly: bool,
    /// The shot number pressed (0-based), if any.
    pub shot: Option<usize>,
    /// Live shots on or off (a live shot: live or locked).
    pub live: bool,
}

const SHOT_KEYS: [Key; 9] = [
    Key::Num1,
    Key::Num2,
    Key::Num3,
    Key::Num4,
    Key::Num5,
    Key::Num6,
    Key::Num7,
    Key::Num8,
    Key::Num9,
];

/// The key for shot `index` (0-based), if it has one.
pub fn shot_key(index: usize) -> Option<Key> {
    SHOT_KEYS.get(index).copied()
}

/// Take this frame's keys from `ctx`.
pub fn read(ctx: &egui::Context) -> KeyActions {
    ctx.input_mut(|i| {
        let abort = i.consume_key(Modifiers::NONE, Key::Space)
            | i.consume_key(Modifiers::NONE, Key::Escape);
        let fly = i.consume_key(Modifiers::NONE, Key::Enter);
        let shot = SHOT_KEYS
            .iter()
            .position(|k| i.consume_key(Modifiers::NONE, *k));
        let live = i.consume_key(Modifiers::NONE, Key::L);
        KeyActions {
            abort,
            fly,
            shot,
            live,
        }
    })
}
