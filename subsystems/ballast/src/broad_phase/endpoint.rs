//! The endpoints of the sorted lists: one begin and one end per proxy and axis, and the key
//! that orders them.

use serde::{Deserialize, Serialize};

// an endpoint: value and (proxy << 1 | is_end)
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub(super) struct Endpoint {
    pub(super) value: f64,
    pub(super) tag: u32,
}

impl Endpoint {
    #[inline]
    pub(super) fn proxy(self) -> u32 {
        self.tag >> 1
    }
    #[inline]
    pub(super) fn is_end(self) -> bool {
        self.tag & 1 == 1
    }
}

// the sort key: value, then begins before ends, then proxy
#[inline]
pub(super) fn key(e: Endpoint) -> (f64, u32, u32) {
    (e.value, e.tag & 1, e.tag >> 1)
}

#[inline]
pub(super) fn less(a: Endpoint, b: Endpoint) -> bool {
    let (ka, kb) = (key(a), key(b));
    ka.0 < kb.0 || (ka.0 == kb.0 && (ka.1, ka.2) < (kb.1, kb.2))
}
