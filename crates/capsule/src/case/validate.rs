//! [`Case::validate`]: every value against its range, and the checks between keys
//! (the capsule must sink, the run must fit in memory, the CFD settings must fit the
//! capsule and the tube). Errors name the key, the value and the allowed range.

use super::*;

impl Case {
    /// Checks every value; the error names the key, the value and the allowed range.
    pub fn validate(&self) -> Result<(), CaseError> {
        let c = &self.capsule;
        check("capsule.length", c.length, 1e-3, 1.0, false, "m")?;
        check(
            "capsule.radius",
            c.radius,
            0.0,
            0.5 * c.length,
            true,
            "m (at most length/2)",
        )?;
        check(
            "capsule.end_semi_axis",
            c.end_semi_axis,
            0.0,
            1.0,
            true,
            "m",
        )?;
        check("capsule.total_mass", c.total_mass, 0.0, 10.0, true, "kg")?;
        check(
            "capsule.magnet_density",
            c.magnet_density,
            1000.0,
            30000.0,
            false,
            "kg/m^3 (magnet materials: ferrites ~5000, NdFeB ~7500)",
        )?;
        let shape = self.shape()?;
        if shape.cylinder_length < 1e-3 {
            return Err(CaseError::Inconsistent(format!(
                "capsule.end_semi_axis = {}: leaves a cylindrical part of {:.2e} m; the wall line-contact model needs at least 1 mm",
                c.end_semi_axis, shape.cylinder_length
            )));
        }
        let m = &self.magnet;
        for (k, v) in [
            ("magnet.head_diameter", m.head_diameter),
            ("magnet.head_length", m.head_length),
            ("magnet.tail_diameter", m.tail_diameter),
            ("magnet.tail_length", m.tail_length),
        ] {
            check(
                k,
                v,
                0.0,
                2.0 * c.radius,
                true,
                "m (at most the capsule's diameter, 2 capsule.radius, and inside the capsule)",
            )?;
        }
        check(
            "magnet.magnetisation",
            m.magnetisation,
            0.0,
            2e6,
            true,
            "A/m",
        )?;
        let mm = self.magnet_mass();
        if let Some(v) = c.magnet_mass {
            check(
                "capsule.magnet_mass",
                v,
                0.0,
                c.total_mass,
                true,
                "kg (below capsule.total_mass)",
            )?;
        } else if mm >= c.total_mass {
            return Err(CaseError::Inconsistent(format!(
                "magnet mass from capsule.magnet_density x volume = {mm:.3e} kg is not below capsule.total_mass = {}",
                c.total_mass
            )));
        }
        check(
            "spring.stiffness",
            self.spring.stiffness,
            0.0,
            1e6,
            true,
            "N/m",
        )?;
        check(
            "spring.damping",
            self.spring.damping,
            0.0,
            1e3,
            false,
            "N s/m",
        )?;
        check(
            "spring.rest_offset",
            self.spring.rest_offset,
            -0.01,
            0.01,
            false,
            "m",
        )?;
        for (name, s) in [
            ("front", &self.constraints.front),
            ("back", &self.constraints.back),
        ] {
            check(
                &format!("constraints.{name}.gap"),
                s.gap,
                0.0,
                0.02,
                false,
                "m",
            )?;
            check(
                &format!("constraints.{name}.stiffness"),
                s.stiffness,
                0.0,
                1e9,
                true,
                "N/m",
            )?;
            check(
                &format!("constraints.{name}.restitution"),
                s.restitution,
                0.0,
                1.0,
                true,
                "",
            )?;
        }
        let ro = self.spring.rest_offset;
        if ro > self.constraints.front.gap || ro < -self.constraints.back.gap {
            return Err(CaseError::Inconsistent(format!(
                "spring.rest_offset = {ro} lies outside the stops [-{}, {}]",
                self.constraints.back.gap, self.constraints.front.gap
            )));
        }
        check(
            "friction.kinetic",
            self.friction.kinetic,
            0.0,
            2.0,
            false,
            "",
        )?;
        check(
            "friction.static",
            self.friction.static_,
            self.friction.kinetic,
            2.0,
            false,
            "(at least friction.kinetic)",
        )?;
        let d = &self.drive;
        check("drive.frequency", d.frequency, 0.0, 1e4, true, "Hz")?;
        check("drive.duty", d.duty, 0.0, 1.0, true, "")?;
        check(
            "drive.phase",
            d.phase,
            0.0,
            0.999_999,
            false,
            "periods, [0, 1)",
        )?;
        check("drive.amplitude", d.amplitude, -10.0, 10.0, false, "N")?;
        if let Some(v) = d.calibrate_to {
            check("drive.calibrate_to", v, -10.0, 10.0, false, "N")?;
            if d.mode == DriveMode::Prescribed {
                return Err(CaseError::Inconsistent(
                    "drive.calibrate_to is set but drive.mode = \"prescribed\": calibration needs a coil mode".into(),
                ));
            }
        }
        let k = &self.coil;
        check(
            "coil.inner_diameter",
            k.inner_diameter,
            0.0,
            10.0,
            true,
            "m",
        )?;
        check(
            "coil.outer_diameter",
            k.outer_diameter,
            k.inner_diameter,
            10.0,
            true,
            "m (above coil.inner_diameter)",
        )?;
        check("coil.width", k.width, 0.0, 10.0, true, "m")?;
        check("coil.turns", k.turns, 0.0, 1e7, true, "")?;
        check("coil.current", k.current, -1e3, 1e3, false, "A")?;
        check("coil.axial_offset", k.axial_offset, -1.0, 1.0, false, "m")?;
        check(
            "coil.vertical_offset",
            k.vertical_offset,
            0.0,
            1.0,
            false,
            "m",
        )?;
        if let Some(v) = self.drive.calibrate_to {
            // calibration scales the magnetisation by v / F(initial pose): a coil that
            // pulls with no force there (no current, say) cannot be scaled to v
            let f0 = self
                .magnet()
                .axial_force(&self.solenoid(), k.axial_offset, k.vertical_offset);
            if v != 0.0 && f0.abs() <= 1e-300 {
                return Err(CaseError::Inconsistent(format!(
                    "drive.calibrate_to = {} N, but the coil pulls the magnet with {} N at the initial pose (coil.current = {} A): no magnetisation gives the target",
                    fmt_number(v),
                    fmt_number(f0),
                    fmt_number(k.current)
                )));
            }
        }
        let f = &self.fluid;
        let t = &self.tube;
        // the wall's own range first: the tube's bound depends on it
        check("wall.thickness", self.wall.thickness, 0.0, 0.5, true, "m")?;
        check(
            "tube.inner_diameter",
            t.inner_diameter,
            2.0 * (c.radius + self.wall.thickness),
            1.0,
            true,
            "m (above the capsule diameter plus twice the wall)",
        )?;
        check("tube.length", t.length, 0.0, 100.0, true, "m")?;
        let lumen_d = t.inner_diameter - 2.0 * self.wall.thickness;
        check(
            "fluid.coverage",
            f.coverage,
            0.0,
            0.999 * lumen_d / (2.0 * c.radius),
            false,
            "(liquid depth / capsule height, below the lumen)",
        )?;
        check("fluid.viscosity", f.viscosity, 0.0, 1e4, true, "Pa s")?;
        check("fluid.density", f.density, 0.0, 3e4, true, "kg/m^3")?;
        check(
            "fluid.surface_tension",
            f.surface_tension,
            0.0,
            10.0,
            false,
            "N/m",
        )?;
        check(
            "fluid.gas_density",
            f.gas_density,
            0.0,
            f.density,
            false,
            "kg/m^3 (below fluid.density)",
        )?;
        check(
            "fluid.gas_viscosity",
            f.gas_viscosity,
            0.0,
            1e4,
            false,
            "Pa s",
        )?;
        check("fluid.gravity", f.gravity, 0.0, 100.0, false, "m/s^2")?;
        let r = &f.reduced;
        check(
            "fluid.reduced.film_thickness",
            r.film_thickness,
            1e-7,
            c.radius,
            false,
            "m (from 0.1 um, below the tissue's roughness, to the capsule radius)",
        )?;
        check("fluid.reduced.back_flow", r.back_flow, 0.0, 1.0, false, "")?;
        check("fluid.reduced.form_drag", r.form_drag, 0.0, 10.0, false, "")?;
        if let Some(v) = r.added_mass_coefficient {
            check(
                "fluid.reduced.added_mass_coefficient",
                v,
                0.0,
                100.0,
                false,
                "",
            )?;
        }
        if let Some(v) = r.shear_coefficient {
            check("fluid.reduced.shear_coefficient", v, 0.0, 1e4, false, "m")?;
        }
        if let Some(v) = r.blockage_coefficient {
            check(
                "fluid.reduced.blockage_coefficient",
                v,
                0.0,
                1e4,
                false,
                "m",
            )?;
        }
        let w = &self.wall;
        check(
            "wall.thickness",
            w.thickness,
            0.0,
            0.5 * t.inner_diameter - c.radius,
            true,
            "m",
        )?;
        check("wall.e_i", w.e_i, 0.0, 1e12, false, "Pa")?;
        check("wall.e_inf", w.e_inf, 0.0, 1e12, true, "Pa")?;
        check("wall.eta_i", w.eta_i, 0.0, 1e15, true, "Pa s")?;
        check("wall.poisson", w.poisson, -1.0, 0.4999, true, "")?;
        check("wall.density", w.density, 0.0, 3e4, true, "kg/m^3")?;
        let tm = &self.time;
        check("time.settle", tm.settle, 0.0, 100.0, false, "s")?;
        check("time.actuation", tm.actuation, 0.0, 1000.0, false, "s")?;
        check(
            "output.interval",
            self.output.interval,
            1e-7,
            1.0,
            false,
            "s",
        )?;
        check("time.rtol", tm.rtol, 1e-13, 1e-3, false, "")?;
        check(
            "time.event_tolerance",
            tm.event_tolerance,
            1e-14,
            1e-5,
            false,
            "s",
        )?;
        let samples = (tm.settle + tm.actuation) / self.output.interval;
        if samples > MAX_SAMPLES {
            return Err(CaseError::Inconsistent(format!(
                "output.interval = {} over time.settle + time.actuation = {} s gives {samples:.2e} samples (~{:.0} MB of memory, ~{:.0} MB of CSV); at most {MAX_SAMPLES:.0e}: raise output.interval",
                self.output.interval,
                tm.settle + tm.actuation,
                samples * 120.0 / 1e6,
                samples * 160.0 / 1e6
            )));
        }
        // The capsule must sink.
        let v = shape.volume();
        let vs = shape.submerged_volume(f.coverage * 2.0 * c.radius);
        if f.model == FluidKind::Cfd {
            f.cfd.validate(&crate::cfd_spec::CfdContext {
                capsule_length: c.length,
                capsule_radius: c.radius,
                lumen_radius: 0.5 * self.tube.inner_diameter - self.wall.thickness,
                tube_length: self.tube.length,
                drive_frequency: self.drive.frequency,
                duration: self.time.settle + self.time.actuation,
                actuation: self.time.actuation,
            })?;
        } else {
            f.cfd.validate_alone()?;
        }
        let lift = if f.model != FluidKind::None {
            f.gravity * (f.density * vs + f.gas_density * (v - vs))
        } else {
            0.0
        };
        if lift >= c.total_mass * f.gravity && f.gravity > 0.0 {
            return Err(CaseError::Inconsistent(format!(
                "the capsule floats: buoyancy {lift:.3e} N is not below its weight {:.3e} N (capsule.total_mass, fluid.density, fluid.coverage)",
                c.total_mass * f.gravity
            )));
        }
        Ok(())
    }
}
