//! The queue between the simulation and the writer thread: bounded (a slow disk slows the
//! simulation instead of filling memory), and the writer is woken only for a frame worth
//! waking it for.
//!
//! Waking a sleeping thread is a system call on the simulation's serial path (a futex wake:
//! 1.3 % of a watch-list-only recording's profile, twice the watch sampling itself). A
//! watch-only frame comes every watch tick (1500 times in 30 s at 50 Hz); it waits in the
//! queue for a frame that wakes the writer: a fleet snapshot, a flush, the queue filling up,
//! the end. The writer then writes everything waiting, in order, so the file is the same;
//! it also looks by itself after each nap.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{self, Receiver, SendError, SyncSender, TryRecvError};
use std::thread::Thread;
use std::time::Duration;

use super::snapshot::Frame;

/// What the simulation sends the writer thread.
pub(crate) enum ToWriter {
    Frame(Box<Frame>),
    /// Write nothing more: finish the file.
    Finish,
}

/// Longest the writer sleeps with frames possibly waiting (it is woken sooner for fleet
/// snapshots, flushes and a queue that fills up).
pub const WRITER_NAP: Duration = Duration::from_millis(20);

/// The simulation's end: sends frames, waking the writer when the frame asks for it or the
/// queue is filling up. Clones share the queue.
#[derive(Clone)]
pub(crate) struct FrameSender {
    /// `None` only while dropping (so the writer, woken, finds the queue closed).
    sender: Option<SyncSender<ToWriter>>,
    queued: Arc<AtomicUsize>,
    wake_at: usize,
    writer: Thread,
}

/// The writer's end: yields messages in order, napping while there are none, until every
/// sender is gone.
pub(crate) struct FrameReceiver {
    receiver: Receiver<ToWriter>,
    queued: Arc<AtomicUsize>,
    nap: Duration,
}

/// A queue of `capacity` messages whose writer naps at most `nap` between looks; the sender
/// wakes it once `capacity − 2` wait (before the simulation would block on a full queue).
/// Returns a maker of the sender, to be given the thread that receives, and the receiver.
pub(crate) fn frame_queue(capacity: usize, nap: Duration) -> (impl FnOnce(Thread) -> FrameSender, FrameReceiver) {
    let (sender, receiver) = mpsc::sync_channel(capacity);
    let queued = Arc::new(AtomicUsize::new(0));
    let wake_at = capacity.saturating_sub(2).max(1);
    let shared = Arc::clone(&queued);
    let make_sender = move |writer| FrameSender { sender: Some(sender), queued: shared, wake_at, writer };
    (make_sender, FrameReceiver { receiver, queued, nap })
}

impl FrameSender {
    /// Queues `message` (blocking while the queue is full); wakes the writer if `wake` or the
    /// queue is filling up, and says whether it did. Fails once the writer has stopped.
    pub(crate) fn send(&self, message: ToWriter, wake: bool) -> Result<bool, SendError<ToWriter>> {
        let waiting = self.queued.fetch_add(1, Ordering::AcqRel) + 1;
        let filling = waiting >= self.wake_at;
        if filling {
            self.writer.unpark();
        }
        let sent = match &self.sender {
            Some(sender) => sender.send(message),
            None => Err(SendError(message)),
        };
        if sent.is_err() {
            self.queued.fetch_sub(1, Ordering::AcqRel);
        }
        if wake {
            self.writer.unpark();
        }
        sent.map(|()| wake || filling)
    }
}

impl Drop for FrameSender {
    /// The writer learns that a sender is gone without waiting for its nap to end.
    fn drop(&mut self) {
        drop(self.sender.take());
        self.writer.unpark();
    }
}

impl Iterator for FrameReceiver {
    type Item = ToWriter;

    fn next(&mut self) -> Option<ToWriter> {
        loop {
            match self.receiver.try_recv() {
                Ok(message) => {
                    self.queued.fetch_sub(1, Ordering::AcqRel);
                    return Some(message);
                }
                Err(TryRecvError::Empty) => std::thread::park_timeout(self.nap),
                Err(TryRecvError::Disconnected) => return None,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Longer than any test: a frame the writer takes was taken because it was woken.
    const FOREVER: Duration = Duration::from_secs(3600);
    /// How long a test waits for what must happen at once before it fails (not a speed limit).
    const PATIENCE: Duration = Duration::from_secs(30);

    fn frame(step_index: u64) -> ToWriter {
        ToWriter::Frame(Box::new(Frame { step_index, ..Frame::default() }))
    }

    fn step_of(message: ToWriter) -> Option<u64> {
        match message {
            ToWriter::Frame(frame) => Some(frame.step_index),
            ToWriter::Finish => None,
        }
    }

    /// A writer thread that reports each message it takes.
    fn writer(mut receiver: FrameReceiver) -> (std::thread::JoinHandle<()>, Receiver<Option<u64>>) {
        let (report, taken) = mpsc::channel();
        let thread = std::thread::spawn(move || {
            for message in receiver.by_ref() {
                let _ = report.send(step_of(message));
            }
        });
        (thread, taken)
    }

    #[test]
    fn quiet_frames_do_not_wake_the_writer_and_a_waking_frame_brings_them_all_in_order() {
        let (make_sender, receiver) = frame_queue(8, FOREVER);
        let (thread, taken) = writer(receiver);
        let sender = make_sender(thread.thread().clone());
        // Fewer than capacity − 2 waiting, however many the writer took before it first
        // napped: none of these wakes it (whether a woken thread runs at once is the
        // scheduler's business; what the sender decided is not).
        for step in 0..5 {
            assert!(!sender.send(frame(step), false).unwrap(), "quiet frame {step} woke the writer");
        }
        assert!(sender.send(frame(5), true).unwrap());
        let all: Vec<_> = (0..6).map(|_| taken.recv_timeout(PATIENCE)).collect();
        assert_eq!(all, (0..6).map(|step| Ok(Some(step))).collect::<Vec<_>>());
        drop(sender);
        thread.join().unwrap();
    }

    #[test]
    fn quiet_frames_wake_the_writer_before_the_queue_is_full_and_dropping_the_sender_ends_it() {
        let (make_sender, receiver) = frame_queue(4, FOREVER);
        let (thread, taken) = writer(receiver);
        let sender = make_sender(thread.thread().clone());
        // None asks to wake the writer: without the wake as the queue fills, the fifth send
        // would block for ever on a full queue (on its own thread, so that this one fails).
        std::thread::spawn(move || {
            for step in 0..10 {
                sender.send(frame(step), false).unwrap();
            }
        });
        let all: Vec<_> = (0..10).map(|_| taken.recv_timeout(PATIENCE)).collect();
        assert_eq!(all, (0..10).map(|step| Ok(Some(step))).collect::<Vec<_>>());
        assert_eq!(taken.recv_timeout(PATIENCE), Err(mpsc::RecvTimeoutError::Disconnected), "the writer ended");
        thread.join().unwrap();
    }
}
