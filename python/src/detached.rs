//! Long computations with the GIL released, interruptible from Python: the work runs on a
//! worker thread while the calling thread watches, running Python's signal handlers (Ctrl-C)
//! and the caller's progress callback after every load step.

use floecrack::solver::Cancel;
use pyo3::prelude::*;
use std::sync::Mutex;
use std::sync::mpsc;

/// The worker's side of the load steps: each finished step goes to the calling thread, which
/// answers once it has run the signal handlers and the progress callback.
pub(crate) struct Steps {
    sender: mpsc::Sender<(usize, Option<String>)>,
    answers: mpsc::Receiver<()>,
    /// Whether the callback wants each step's JSON.
    with_json: bool,
    index: usize,
    cancel: Cancel,
}

impl Steps {
    /// Reports a finished load step (`summary.json`'s dict of it, for the callback) and waits
    /// until the calling thread has seen it; nothing once the run is being cancelled.
    pub(crate) fn report(&mut self, step: &impl serde::Serialize) {
        self.index += 1;
        if self.cancel.is_cancelled() {
            return;
        }
        let text = self
            .with_json
            .then(|| serde_json::to_string(step).ok())
            .flatten();
        if self.sender.send((self.index, text)).is_ok() {
            let _ = self.answers.recv();
        }
    }
}

/// Runs `work` on a worker thread with the GIL released, while the calling thread watches:
/// after every load step the worker reports ([`Steps::report`]), the calling thread takes
/// the GIL to run Python's signal handlers and call `progress(index, step_json)` (the worker
/// waits for it), and between steps it does the same for the signal handlers every 50 ms.
/// A Ctrl-C (`KeyboardInterrupt`) or an exception of `progress` raises `cancel`, which the
/// work's staggered iteration must look at (`Staggered::set_cancel`), so the work stops
/// within one iteration, and that exception is returned, whatever the work returned. A panic
/// of the work is resumed on the calling thread.
pub(crate) fn detached<T: Send>(
    py: Python<'_>,
    cancel: &Cancel,
    progress: Option<Py<PyAny>>,
    work: impl FnOnce(&mut Steps) -> T + Send,
) -> PyResult<T> {
    let stopped: Mutex<Option<PyErr>> = Mutex::new(None);
    let stop = |e: PyErr| {
        if let Ok(mut s) = stopped.lock() {
            s.get_or_insert(e);
        }
        cancel.cancel();
    };
    let (sender, steps) = mpsc::channel::<(usize, Option<String>)>();
    let (answer, answers) = mpsc::channel::<()>();
    let mut reporter = Steps {
        sender,
        answers,
        with_json: progress.is_some(),
        index: 0,
        cancel: cancel.clone(),
    };
    let outcome = py.detach(|| {
        // Receivers are owned by the thread that reads them.
        let steps = steps;
        std::thread::scope(|scope| {
            let worker = scope.spawn(move || {
                let out = work(&mut reporter);
                // The channel closes when the worker is done, which ends the watch.
                drop(reporter);
                out
            });
            loop {
                match steps.recv_timeout(std::time::Duration::from_millis(50)) {
                    Ok((index, text)) => {
                        let checked = Python::attach(|py| -> PyResult<()> {
                            py.check_signals()?;
                            if let (Some(callback), Some(text)) = (&progress, text) {
                                callback.call1(py, (index, text))?;
                            }
                            Ok(())
                        });
                        if let Err(e) = checked {
                            stop(e);
                        }
                        let _ = answer.send(());
                    }
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        if !cancel.is_cancelled()
                            && let Err(e) = Python::attach(|py| py.check_signals())
                        {
                            stop(e);
                        }
                    }
                    Err(mpsc::RecvTimeoutError::Disconnected) => break,
                }
            }
            worker.join()
        })
    });
    // A Ctrl-C or an exception of `progress` wins over how the work ended (cancelled, or
    // finished when it came after the last iteration).
    if let Some(e) = stopped.lock().ok().and_then(|mut s| s.take()) {
        return Err(e);
    }
    match outcome {
        Ok(result) => Ok(result),
        Err(payload) => std::panic::resume_unwind(payload),
    }
}
