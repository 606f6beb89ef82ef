//! Which frames of a recording a player, a viewer or an export takes: every `increment`-th of
//! those whose time lies between two times.

use super::reader::RecordReader;
use crate::error::IoError;

/// Every `increment`-th frame of those with a time in `[from, to]` (s; both included, either
/// open).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FramePick {
    /// Every this many frames of the window (1 or 0: all).
    pub increment: usize,
    /// From this model time (s).
    pub from: Option<f64>,
    /// To this model time (s).
    pub to: Option<f64>,
}

impl FramePick {
    /// The indices of the frames with times `times` that the pick takes, in order.
    pub fn indices(&self, times: impl IntoIterator<Item = f64>) -> Vec<usize> {
        times
            .into_iter()
            .enumerate()
            .filter(|&(_, t)| self.from.is_none_or(|f| t >= f) && self.to.is_none_or(|e| t <= e))
            .map(|(k, _)| k)
            .step_by(self.increment.max(1))
            .collect()
    }

    /// The window in words: "between t = 0.1 s and the end".
    pub fn window(&self) -> String {
        let bound =
            |t: Option<f64>, open: &str| t.map_or_else(|| open.into(), |t| format!("t = {t} s"));
        format!(
            "between {} and {}",
            bound(self.from, "the start"),
            bound(self.to, "the end")
        )
    }
}

impl RecordReader {
    /// The frames `pick` takes of this recording; none is an error that names the file and
    /// says which times it holds.
    pub fn pick(&self, pick: &FramePick) -> Result<Vec<usize>, IoError> {
        let picked = pick.indices((0..self.len()).map(|k| self.time(k).unwrap_or(f64::NAN)));
        if picked.is_empty() {
            let held = match (self.time(0), self.time(self.len().saturating_sub(1))) {
                (Some(a), Some(b)) => format!(" from t = {a} s to {b} s"),
                _ => String::new(),
            };
            return Err(IoError::Record {
                path: self.path().to_path_buf(),
                message: format!(
                    "no frame {}: the recording has {} frames{held}",
                    pick.window(),
                    self.len()
                ),
            });
        }
        Ok(picked)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_window_and_the_increment_pick_the_frames() {
        let times = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5];
        let p = |increment, from, to| FramePick {
            increment,
            from,
            to,
        };
        assert_eq!(p(1, None, None).indices(times), [0, 1, 2, 3, 4, 5]);
        assert_eq!(p(2, None, None).indices(times), [0, 2, 4]);
        assert_eq!(p(2, Some(0.1), Some(0.4)).indices(times), [1, 3]);
        assert!(p(1, Some(0.6), None).indices(times).is_empty());
        assert_eq!(
            p(1, Some(5.0), None).window(),
            "between t = 5 s and the end"
        );
    }
}
