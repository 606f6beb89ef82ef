//! Per-step lists that keep their memory from step to step.

/// Empties `v` and makes room for `n` items. When it has to grow, it takes `n` and an eighth
/// more instead of doubling: the lists of a step (contacts, their forces, the pairs) follow a
/// count that changes slowly, and doubling would leave up to half of the largest list unused
/// for the rest of the run.
pub fn clear_with_room<T>(v: &mut Vec<T>, n: usize) {
    v.clear();
    if v.capacity() < n {
        v.reserve_exact(n + n / 8);
    }
}

/// Makes room in `v` for `extra` more items, growing as [`clear_with_room`] does (to the
/// length needed and an eighth more, at least 16 items) rather than doubling.
pub fn reserve_with_room<T>(v: &mut Vec<T>, extra: usize) {
    let n = v.len() + extra;
    if v.capacity() < n {
        v.reserve_exact(n + (n / 8).max(16) - v.len());
    }
}

/// Pushes `x` onto `v`, growing as [`reserve_with_room`] does: for a list that is refilled
/// at every step from a count that changes slowly (the contacts).
#[inline]
pub fn push_with_room<T>(v: &mut Vec<T>, x: T) {
    if v.len() == v.capacity() {
        reserve_with_room(v, 1);
    }
    v.push(x);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn growing_takes_an_eighth_more_and_shrinking_keeps_the_memory() {
        let mut v: Vec<u64> = Vec::new();
        clear_with_room(&mut v, 1000);
        assert!(v.is_empty());
        assert!((1000..=1125).contains(&v.capacity()));
        v.extend(0..1000);
        clear_with_room(&mut v, 10);
        assert!(v.is_empty() && v.capacity() >= 1000);
    }

    #[test]
    fn pushing_past_the_room_takes_an_eighth_more_not_double() {
        let mut v: Vec<u64> = Vec::new();
        clear_with_room(&mut v, 800);
        let room = v.capacity();
        v.extend(0..room as u64);
        push_with_room(&mut v, 0);
        assert!(
            v.capacity() <= (room + 1) + (room + 1) / 8,
            "{}",
            v.capacity()
        );
        reserve_with_room(&mut v, 5000);
        let n = room + 1 + 5000;
        assert!((n..=n + n / 8).contains(&v.capacity()));
        let mut small: Vec<u64> = Vec::new();
        push_with_room(&mut small, 1);
        assert_eq!(
            small.capacity(),
            17,
            "a small list takes 16 more, not one by one"
        );
    }
}
