//! A computation on its own thread, polled once a frame.
//!
//! The channel alone says how the thread ended: its value, or, when the
//! thread dropped the sender without sending (it panicked), a failure with
//! the panic's message; so a dead thread can never leave the app polling.

use std::sync::mpsc;
use std::thread::JoinHandle;

/// A thread computing one `T`.
#[derive(Debug)]
pub struct Worker<T> {
    rx: mpsc::Receiver<T>,
    handle: Option<JoinHandle<()>>,
}

impl<T: Send + 'static> Worker<T> {
    /// Runs `work` on a new thread.
    pub fn spawn(work: impl FnOnce() -> T + Send + 'static) -> Worker<T> {
        let (tx, rx) = mpsc::channel();
        let handle = std::thread::spawn(move || {
            // The receiver is gone only if the worker was dropped: nobody
            // waits for the value.
            let _ = tx.send(work());
        });
        Worker {
            rx,
            handle: Some(handle),
        }
    }

    /// `None` while the thread runs; then its value, or why there is none
    /// ("the worker thread panicked: …").
    pub fn poll(&mut self) -> Option<Result<T, String>> {
        match self.rx.try_recv() {
            Ok(value) => Some(Ok(value)),
            Err(mpsc::TryRecvError::Empty) => None,
            Err(mpsc::TryRecvError::Disconnected) => {
                // The sender is dropped while the thread unwinds: join it
                // for the panic's message.
                Some(Err(match self.handle.take().map(JoinHandle::join) {
                    Some(Err(payload)) => {
                        format!("the worker thread panicked: {}", panic_message(payload))
                    }
                    _ => "the worker thread ended without a result".to_owned(),
                }))
            }
        }
    }
}

/// The message of a panic's payload (what `panic!` was given, when it was
/// text).
pub fn panic_message(payload: Box<dyn std::any::Any + Send>) -> String {
    match payload.downcast::<String>() {
        Ok(s) => *s,
        Err(payload) => match payload.downcast::<&'static str>() {
            Ok(s) => (*s).to_owned(),
            Err(_) => "a panic without a message".to_owned(),
        },
    }
}
