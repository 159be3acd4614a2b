//! The engine of `sphgas watch`: a thread of its own ([`worker`]) steps the
//! simulation at full speed and, at most once per hand-over interval (and at
//! every change of state), leaves a [`Frame`](messages::Frame) in a shared
//! [`Outbox`](messages::Outbox) slot that the screen takes when it redraws. A
//! frame the screen has not taken yet is replaced, never queued, so a slow
//! terminal cannot slow the engine or fill memory. [`Control`](messages::Control)
//! messages arrive on a channel that the engine looks at between steps. What
//! goes back and forth is in [`messages`]: the App and the views need only that.

pub mod messages;
pub mod worker;
