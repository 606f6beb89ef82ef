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
}
