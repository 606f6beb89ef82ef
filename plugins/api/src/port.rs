//! The kinds of port an element is attached to, and their sizes.

/// What a port of an element is attached to, as a byte in
/// [`ForcePluginV1::port_kinds`](crate::ForcePluginV1::port_kinds).
#[repr(u8)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PortKind {
    /// A body or the base: 3 coordinates, `u`, `w` (m) and `phi` (rad) of the centre of mass.
    Body = 0,
    /// A joint coordinate: 1 coordinate (m or rad).
    Dof = 1,
}

impl PortKind {
    /// Number of coordinates of a port of this kind.
    pub const fn size(self) -> usize {
        match self {
            PortKind::Body => 3,
            PortKind::Dof => 1,
        }
    }

    /// The kind encoded by a byte of
    /// [`ForcePluginV1::port_kinds`](crate::ForcePluginV1::port_kinds), if it is a known one.
    pub const fn from_u8(byte: u8) -> Option<Self> {
        match byte {
            0 => Some(PortKind::Body),
            1 => Some(PortKind::Dof),
            _ => None,
        }
    }
}
