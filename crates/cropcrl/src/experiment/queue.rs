//! The order an experiment's trainings run in: each free job takes the first unit of the plan
//! that can start, and a sequence that borrows another's first task (`crl
//! --first-task-from`) can start once that lender has finished, not before, and not only when
//! every other training has.

use super::units::{Unit, UnitRequest};
use std::collections::{HashSet, VecDeque};
use std::sync::{Condvar, Mutex, MutexGuard};

/// The id of the unit whose first task `unit` borrows (its run folder is
/// `@OUT@/units/<id>/run`).
pub fn lender(unit: &Unit) -> Option<String> {
    match &unit.request {
        UnitRequest::Crl(a) => a
            .first_task_from
            .as_ref()
            .and_then(|p| p.parent())
            .and_then(|p| p.file_name())
            .map(|n| n.to_string_lossy().into_owned()),
        _ => None,
    }
}

/// Units waiting for a job, shared by the jobs.
pub struct UnitQueue {
    state: Mutex<State>,
    changed: Condvar,
}

struct State {
    waiting: VecDeque<Unit>,
    /// Ids of this queue's units not finished yet (waiting or running).
    unfinished: HashSet<String>,
}

impl UnitQueue {
    pub fn new(units: Vec<Unit>) -> Self {
        let unfinished = units.iter().map(|u| u.id.clone()).collect();
        UnitQueue {
            state: Mutex::new(State {
                waiting: units.into(),
                unfinished,
            }),
            changed: Condvar::new(),
        }
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The first waiting unit that can start (its lender, if it is one of this queue's, has
    /// finished), waiting while none can; `None` once every unit has been taken. A lender is
    /// never a borrower, so while units wait one of them can start or one is running.
    pub fn next(&self) -> Option<Unit> {
        let mut state = self.lock();
        loop {
            if state.waiting.is_empty() {
                return None;
            }
            let ready = state
                .waiting
                .iter()
                .position(|u| lender(u).is_none_or(|l| !state.unfinished.contains(&l)));
            if let Some(i) = ready {
                return state.waiting.remove(i);
            }
            state = self.changed.wait(state).unwrap_or_else(|e| e.into_inner());
        }
    }

    /// Marks a taken unit finished (done or failed), waking the jobs that wait for it.
    pub fn finished(&self, id: &str) {
        self.lock().unfinished.remove(id);
        self.changed.notify_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::commands::crl::CrlRequest;
    use crate::experiment::units::UnitKind;
    use std::sync::mpsc;
    use std::time::Duration;

    fn unit(id: &str, borrows: Option<&str>) -> Unit {
        Unit {
            id: id.into(),
            kind: UnitKind::Crl,
            request: UnitRequest::Crl(CrlRequest {
                first_task_from: borrows.map(|l| format!("@OUT@/units/{l}/run").into()),
                ..CrlRequest::default()
            }),
            policy: None,
            group: String::new(),
            cost: 1.0,
        }
    }

    #[test]
    fn a_borrower_starts_when_its_lender_is_done_and_not_before() {
        let queue = UnitQueue::new(vec![
            unit("lender", None),
            unit("borrower", Some("lender")),
            unit("other", None),
            unit("outside", Some("done-before")),
        ]);
        assert_eq!(lender(&unit("b", Some("x"))).as_deref(), Some("x"));
        let take = |q: &UnitQueue| q.next().map(|u| u.id);
        assert_eq!(take(&queue).as_deref(), Some("lender"));
        // the borrower waits; the others do not wait for it (a lender outside this queue
        // finished in an earlier run)
        assert_eq!(take(&queue).as_deref(), Some("other"));
        assert_eq!(take(&queue).as_deref(), Some("outside"));
        std::thread::scope(|s| {
            let (tx, rx) = mpsc::channel();
            let queue = &queue;
            s.spawn(move || tx.send(take(queue)).unwrap());
            assert!(rx.recv_timeout(Duration::from_millis(200)).is_err());
            queue.finished("other");
            assert!(rx.recv_timeout(Duration::from_millis(200)).is_err());
            queue.finished("lender");
            let got = rx.recv_timeout(Duration::from_secs(10)).unwrap();
            assert_eq!(got.as_deref(), Some("borrower"));
        });
        assert_eq!(take(&queue), None);
    }
}
