//! Typed handles to subsystems (rapier's sets and handles): a caller that added a subsystem,
//! or found it by type, reaches it as its own type without downcasting.

use super::Simulation;
use crate::error::CoreError;
use crate::subsystem::{Coords, Subsystem};
use std::any::Any;
use std::marker::PhantomData;

/// A subsystem of type `T` in a [`Simulation`]: its place among the subsystems (1 is the
/// first after the main system). Handles are copied freely; one of another simulation with
/// another subsystem at that place is refused by [`Simulation::try_get`].
pub struct Handle<T> {
    index: usize,
    _type: PhantomData<fn() -> T>,
}

impl<T> Clone for Handle<T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for Handle<T> {}

impl<T> PartialEq for Handle<T> {
    fn eq(&self, other: &Self) -> bool {
        self.index == other.index
    }
}

impl<T> Eq for Handle<T> {}

impl<T> std::fmt::Debug for Handle<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Handle<{}>({})", std::any::type_name::<T>(), self.index)
    }
}

impl<T> Handle<T> {
    /// The subsystem's global index: 0 is the main system, so this is at least 1 (the index
    /// that [`Simulation::coords`] and [`Simulation::range`] take).
    pub fn index(self) -> usize {
        self.index
    }
}

impl Simulation {
    /// Adds a subsystem after the others and returns its handle. Its coordinates join the
    /// state at once, after everyone else's; the integrator's history restarts.
    pub fn add<T: Subsystem>(&mut self, subsystem: T) -> Handle<T> {
        self.subsystems.push(Box::new(subsystem));
        self.setup();
        Handle {
            index: self.subsystems.len(),
            _type: PhantomData,
        }
    }

    /// The handle of the first subsystem of type `T`, if there is one.
    pub fn find<T: Subsystem>(&self) -> Option<Handle<T>> {
        self.subsystems
            .iter()
            .position(|s| (s.as_ref() as &dyn Any).is::<T>())
            .map(|i| Handle {
                index: i + 1,
                _type: PhantomData,
            })
    }

    /// The subsystem of a handle, or an error when the handle is of another simulation.
    pub fn try_get<T: Subsystem>(&self, h: Handle<T>) -> Result<&T, CoreError> {
        self.subsystems
            .get(h.index.wrapping_sub(1))
            .and_then(|s| (s.as_ref() as &dyn Any).downcast_ref::<T>())
            .ok_or_else(|| foreign::<T>(h.index))
    }

    /// The subsystem of a handle.
    ///
    /// # Panics
    /// When the handle is of another simulation whose subsystem at that place is of another
    /// type (a programming error, like indexing a vector out of bounds).
    pub fn get<T: Subsystem>(&self, h: Handle<T>) -> &T {
        match self.try_get(h) {
            Ok(s) => s,
            Err(e) => panic!("{e}"),
        }
    }

    /// The subsystem of a handle, mutably, for changes that keep its coordinates and its
    /// topology (parameters, selections, diagnostics). A change of its dofs or topology goes
    /// through [`Simulation::edit`], which keeps the state and the subsystem in step.
    ///
    /// # Panics
    /// As [`Simulation::get`].
    pub fn get_mut<T: Subsystem>(&mut self, h: Handle<T>) -> &mut T {
        let index = h.index;
        match self
            .subsystems
            .get_mut(index.wrapping_sub(1))
            .and_then(|s| (s.as_mut() as &mut dyn Any).downcast_mut::<T>())
        {
            Some(s) => s,
            None => panic!("{}", foreign::<T>(index)),
        }
    }

    /// A subsystem with its own coordinates, read-only.
    pub fn with_coords<T: Subsystem>(&self, h: Handle<T>) -> (&T, Coords<'_>) {
        (self.get(h), self.coords(h.index))
    }
}

fn foreign<T>(index: usize) -> CoreError {
    CoreError::Handle {
        index,
        type_name: std::any::type_name::<T>(),
    }
}
