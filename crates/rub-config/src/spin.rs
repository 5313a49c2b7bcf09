//! Validation of `[spin]` (physics.md §6): prescribed (the `[simulate]` spin or ramp,
//! the default and the path every earlier config takes) or free, with its polar inertia,
//! bearing drag and drive torque, into [`rub_dynamics::FreeSpinOptions`].

use rub_dynamics::{CupAnemometer, DriveTorque, FreeSpinOptions};
use rub_model::System;

use crate::error::ConfigError;
use crate::rules::{
    finite, identity, integer_or, invalid, non_negative, one_of_units, positive, structural,
};
use crate::schema::{keys_given, SpinFile};

type Result<T> = std::result::Result<T, ConfigError>;

/// Default air density (kg/m³): ISA sea level, 15 °C.
pub const DEFAULT_AIR_DENSITY: f64 = 1.225;
/// Default drag coefficient of a hemispherical cup's concave face (Hoerner, Fluid-Dynamic
/// Drag, 1965, ch. 3: open hemisphere facing the flow, 1.42).
pub const DEFAULT_DRAG_CONCAVE: f64 = 1.42;
/// Default drag coefficient of its convex face (Hoerner: 0.38).
pub const DEFAULT_DRAG_CONVEX: f64 = 0.38;
/// Default number of cups.
pub const DEFAULT_CUPS: i64 = 3;

/// `[spin] track_window_s` (s), validated `> 0`; `None` when absent.
pub fn track_window(file: Option<&SpinFile>) -> Result<Option<f64>> {
    match file.and_then(|f| f.track_window_s) {
        Some(value) => Ok(Some(positive("spin.track_window_s", value)?)),
        None => Ok(None),
    }
}

/// `[spin]` into the free spin's options; `None` = prescribed (no `[spin]`, or
/// `mode = "prescribed"` with no other key).
pub fn spin(file: Option<&SpinFile>, system: &System) -> Result<Option<FreeSpinOptions>> {
    let Some(file) = file else { return Ok(None) };
    let section = "spin";
    match file.mode.as_deref().unwrap_or("prescribed") {
        "prescribed" => {
            let given = keys_given!(file;
                polar_inertia_kg_m2,
                bearing_drag_n_m_s_per_rad,
                drive,
                drive_torque_n_m,
                stall_torque_n_m,
                no_load_speed_rad_per_s,
                no_load_speed_rpm,
                drive_end_time_s,
                track_window_s,
                anemometer,
            );
            if let Some((key, _)) = given.iter().find(|(_, set)| *set) {
                return Err(structural(
                    &format!("{section}.{key}"),
                    "belongs to mode = \"free\"; a prescribed spin is set in [simulate]",
                ));
            }
            return Ok(None);
        }
        "free" => {}
        other => {
            return Err(invalid(
                &format!("{section}.mode"),
                format!("\"{other}\""),
                "must be \"prescribed\" or \"free\"",
            ))
        }
    }
    let polar_inertia = match file.polar_inertia_kg_m2 {
        Some(value) => positive(&format!("{section}.polar_inertia_kg_m2"), value)?,
        None => {
            let model = system.rotor().spin_inertia();
            if model <= 0.0 {
                return Err(structural(
                    &format!("{section}.polar_inertia_kg_m2"),
                    format!(
                        "mode = \"free\" needs a polar inertia: the rotor model has {model} kg·m² (a point mass has none); give polar_inertia_kg_m2"
                    ),
                ));
            }
            model
        }
    };
    let bearing_damping = non_negative(
        &format!("{section}.bearing_drag_n_m_s_per_rad"),
        file.bearing_drag_n_m_s_per_rad.unwrap_or(0.0),
    )?;
    let drive_end_time = match file.drive_end_time_s {
        Some(value) => Some(non_negative(&format!("{section}.drive_end_time_s"), value)?),
        None => None,
    };
    let drive_name = file.drive.as_deref().unwrap_or("none");
    // Keys of the other drives must not be given.
    let keys: [(&str, bool, &[&str]); 5] = keys_given!(file;
        drive_torque_n_m => &["constant"],
        stall_torque_n_m => &["motor"],
        no_load_speed_rad_per_s => &["motor"],
        no_load_speed_rpm => &["motor"],
        anemometer => &["anemometer"],
    );
    for (key, set, drives) in keys {
        if set && !drives.contains(&drive_name) {
            return Err(structural(
                &format!("{section}.{key}"),
                format!("belongs to drive = \"{}\", not \"{drive_name}\"", drives[0]),
            ));
        }
    }
    let drive = match drive_name {
        "none" => DriveTorque::None,
        "constant" => {
            let path = format!("{section}.drive_torque_n_m");
            let torque = file
                .drive_torque_n_m
                .ok_or_else(|| structural(&path, "drive = \"constant\" needs drive_torque_n_m"))?;
            DriveTorque::Constant {
                torque: finite(&path, torque)?,
            }
        }
        "motor" => {
            let path = format!("{section}.stall_torque_n_m");
            let stall = file
                .stall_torque_n_m
                .ok_or_else(|| structural(&path, "drive = \"motor\" needs stall_torque_n_m"))?;
            let stall_torque = positive(&path, stall)?;
            let speed = one_of_units(
                section,
                (
                    "no_load_speed_rpm",
                    file.no_load_speed_rpm,
                    rub_model::rpm_to_rad_per_s,
                ),
                (
                    "no_load_speed_rad_per_s",
                    file.no_load_speed_rad_per_s,
                    identity,
                ),
            )?
            .ok_or_else(|| {
                structural(
                    section,
                    "drive = \"motor\" needs no_load_speed_rad_per_s or no_load_speed_rpm",
                )
            })?;
            DriveTorque::Motor {
                stall_torque,
                no_load_speed: positive(&speed.0, speed.1)?,
            }
        }
        "anemometer" => {
            let path = format!("{section}.anemometer");
            let cup = file.anemometer.as_ref().ok_or_else(|| {
                structural(
                    &path,
                    "drive = \"anemometer\" needs a [spin.anemometer] table",
                )
            })?;
            let cups = integer_or(&format!("{path}.cups"), cup.cups, DEFAULT_CUPS, 1..=64)?;
            let drag_convex = positive(
                &format!("{path}.drag_coefficient_convex"),
                cup.drag_coefficient_convex.unwrap_or(DEFAULT_DRAG_CONVEX),
            )?;
            let concave_path = format!("{path}.drag_coefficient_concave");
            let drag_concave = positive(
                &concave_path,
                cup.drag_coefficient_concave.unwrap_or(DEFAULT_DRAG_CONCAVE),
            )?;
            if drag_concave <= drag_convex {
                return Err(invalid(
                    &concave_path,
                    drag_concave,
                    &format!(
                        "must exceed drag_coefficient_convex ({drag_convex}), or the cups do not turn"
                    ),
                ));
            }
            DriveTorque::Anemometer(CupAnemometer {
                wind_speed: non_negative(
                    &format!("{path}.wind_speed_m_per_s"),
                    cup.wind_speed_m_per_s,
                )?,
                air_density: positive(
                    &format!("{path}.air_density_kg_m3"),
                    cup.air_density_kg_m3.unwrap_or(DEFAULT_AIR_DENSITY),
                )?,
                cup_area: positive(&format!("{path}.cup_area_m2"), cup.cup_area_m2)?,
                arm_radius: positive(&format!("{path}.arm_radius_m"), cup.arm_radius_m)?,
                cups: cups as f64,
                drag_concave,
                drag_convex,
            })
        }
        other => {
            return Err(invalid(
                &format!("{section}.drive"),
                format!("\"{other}\""),
                "must be \"none\", \"constant\", \"motor\" or \"anemometer\"",
            ))
        }
    };
    let options = FreeSpinOptions {
        polar_inertia,
        drive,
        drive_end_time,
        bearing_damping,
    };
    options
        .validate()
        .map_err(|e| structural(section, e.to_string()))?;
    Ok(Some(options))
}
