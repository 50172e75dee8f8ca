//! Bodies: signed-distance shapes and their face/cell fluid fractions.
