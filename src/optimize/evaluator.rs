//! Evaluations for the search stages: a cache keyed by the exact (snapped) design vector, the
//! running log in a deterministic order, the observer and the stop flag.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use rayon::prelude::*;

use super::{DesignObjective, Evaluated, OptimizeError, SolveObserver};

pub struct Evaluator<'a, O: DesignObjective> {
    pub(crate) objective: &'a O,
    cache: Mutex<HashMap<Vec<u64>, Evaluated<O::Details>>>,
    log: Mutex<Vec<Evaluated<O::Details>>>,
    observer: &'a dyn SolveObserver,
    stop: &'a AtomicBool,
}

fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

impl<'a, O: DesignObjective> Evaluator<'a, O> {
    pub fn new(objective: &'a O, observer: &'a dyn SolveObserver, stop: &'a AtomicBool) -> Self {
        Evaluator {
            objective,
            cache: Mutex::new(HashMap::new()),
            log: Mutex::new(Vec::new()),
            observer,
            stop,
        }
    }

    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    pub fn observer(&self) -> &dyn SolveObserver {
        self.observer
    }

    fn snap(&self, x: &[f64]) -> Vec<f64> {
        self.objective
            .variables()
            .iter()
            .zip(x)
            .map(|(v, &xi)| v.snap(xi))
            .collect()
    }

    fn cached(&self, x: &[f64]) -> Option<Evaluated<O::Details>> {
        self.cache
            .lock()
            .ok()
            .and_then(|c| c.get(&bits(x)).cloned())
    }

    /// A design that cannot be flown is infeasible, not the end of the search.
    fn fresh(&self, x: &[f64]) -> Evaluated<O::Details> {
        match self.objective.evaluate(x) {
            Ok(e) => e,
            Err(e) => Evaluated::failed(x.to_vec(), self.objective.constraint_count(), e),
        }
    }

    /// Evaluate a batch in parallel; results in input order. Logging happens afterwards in input
    /// order, so the history does not depend on which thread finished first. A stop request is
    /// seen before every design starts: the designs finished are logged (so the best so far
    /// counts them) and the batch returns `Interrupted` — a stop takes one design's time, not a
    /// batch's.
    pub fn batch(&self, xs: &[Vec<f64>]) -> Result<Vec<Evaluated<O::Details>>, OptimizeError> {
        if self.stopped() {
            return Err(OptimizeError::Interrupted);
        }
        let snapped: Vec<Vec<f64>> = xs.iter().map(|x| self.snap(x)).collect();
        let done = std::sync::atomic::AtomicUsize::new(0);
        let results: Vec<Option<(Evaluated<O::Details>, bool)>> = snapped
            .par_iter()
            .map(|x| {
                let r = match self.cached(x) {
                    Some(e) => (e, false),
                    None if self.stopped() => return None,
                    None => (self.fresh(x), true),
                };
                if snapped.len() > 1 {
                    let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                    self.observer.batch_progress(k, snapped.len());
                }
                Some(r)
            })
            .collect();
        let mut out = Vec::with_capacity(results.len());
        let mut cut = false;
        for r in results {
            let Some((e, fresh)) = r else {
                cut = true;
                continue;
            };
            if fresh {
                let mut cache = self
                    .cache
                    .lock()
                    .map_err(|_| OptimizeError::Internal("evaluation cache poisoned".into()))?;
                if let std::collections::hash_map::Entry::Vacant(slot) = cache.entry(bits(&e.x)) {
                    slot.insert(e.clone());
                    let mut log = self
                        .log
                        .lock()
                        .map_err(|_| OptimizeError::Internal("evaluation log poisoned".into()))?;
                    log.push(e.clone());
                    let best = log
                        .iter()
                        .map(|e| e.penalised())
                        .fold(f64::INFINITY, f64::min);
                    self.observer.evaluated(log.len(), best);
                }
            }
            out.push(e);
        }
        if cut {
            return Err(OptimizeError::Interrupted);
        }
        Ok(out)
    }

    pub fn one(&self, x: &[f64]) -> Result<Evaluated<O::Details>, OptimizeError> {
        Ok(self.batch(&[x.to_vec()])?.remove(0))
    }

    /// An evaluation even after a stop request (the final answer must be reported).
    pub fn settle(&self, x: &[f64]) -> Evaluated<O::Details> {
        let x = self.snap(x);
        self.cached(&x).unwrap_or_else(|| self.fresh(&x))
    }

    /// Evaluations logged so far.
    pub fn count(&self) -> usize {
        self.log.lock().map(|l| l.len()).unwrap_or(0)
    }

    /// The log, in evaluation order.
    pub fn log(&self) -> Result<Vec<Evaluated<O::Details>>, OptimizeError> {
        Ok(self
            .log
            .lock()
            .map_err(|_| OptimizeError::Internal("evaluation log poisoned".into()))?
            .clone())
    }
}
