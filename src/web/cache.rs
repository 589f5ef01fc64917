//! Memo of root loci for the redraw path. A locus over parameter q does not depend on q's own
//! value, so while a user drags the slider of the swept parameter (the default view: T_h swept,
//! T_h dragged), every redraw asks for the same locus: it is computed once and served from here.

use std::collections::HashMap;
use std::sync::Mutex;

use stirling_lab::analysis::AnalysisError;
use stirling_lab::analysis::locus::{Locus, LocusRequest, Spacing, locus};
use stirling_lab::model::{ParamName, Params};

/// Entries kept before the memo is emptied and starts again (a locus is ~30 KB).
const CAPACITY: usize = 256;

#[derive(Clone, PartialEq, Eq, Hash)]
struct Key {
    /// Every parameter's bits, the swept one zeroed.
    params: [u64; 14],
    param: ParamName,
    from: u64,
    to: u64,
    points: usize,
    log: bool,
}

#[derive(Default)]
pub struct LocusCache {
    map: Mutex<HashMap<Key, Locus>>,
}

impl LocusCache {
    pub fn locus(&self, p: &Params, req: &LocusRequest) -> Result<Locus, AnalysisError> {
        let mut params = [0u64; 14];
        for (slot, name) in params.iter_mut().zip(ParamName::ALL) {
            if name != req.param {
                *slot = p.get(name).to_bits();
            }
        }
        let key = Key {
            params,
            param: req.param,
            from: req.from.to_bits(),
            to: req.to.to_bits(),
            points: req.points,
            log: req.spacing == Spacing::Log,
        };
        if let Some(hit) = self.map.lock().unwrap_or_else(|e| e.into_inner()).get(&key) {
            return Ok(hit.clone());
        }
        let l = locus(p, req)?;
        let mut map = self.map.lock().unwrap_or_else(|e| e.into_inner());
        if map.len() >= CAPACITY {
            map.clear();
        }
        map.insert(key, l.clone());
        Ok(l)
    }
}
