//! Builders shared by the integration tests of `rub-model`.

use rub_model::{Body, System};

/// `rotor` beside a free 1 kg point-mass stator, nothing between them: the system of a
/// test that looks at the rotor alone.
pub fn beside_free_stator(rotor: Body) -> System {
    System::new(
        rotor,
        Body::point_mass("stator", 1.0).unwrap(),
        vec![],
        vec![],
    )
    .unwrap()
}
