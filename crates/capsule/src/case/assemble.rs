//! [`Case::assemble`]: the physical models of a valid case (mechanics, drive, fluid,
//! wall), its derived quantities, and the runs built on them.

use super::*;

impl Case {
    /// Builds the models. The case must be valid. A case with `fluid.model = "cfd"`
    /// needs the CFD model from outside this crate: use [`Case::assemble_with`].
    pub fn assemble(&self) -> Result<Assembled, CaseError> {
        self.assemble_with(&|_case: &Case| {
            Err(CaseError::Inconsistent(
                "fluid.model = \"cfd\" is built by the coupling crate (run it with capsim, or give Case::assemble_with the CFD model)".into(),
            ))
        })
    }

    /// Builds the models, taking the fluid model from `external` when the case asks
    /// for one this crate does not build (`fluid.model = "cfd"`).
    pub fn assemble_with(&self, external: &ExternalFluid<'_>) -> Result<Assembled, CaseError> {
        self.validate()?;
        let shape = self.shape()?;
        let c = &self.capsule;
        let f = &self.fluid;
        let m_magnet = self.magnet_mass();
        let m_shell = c.total_mass - m_magnet;
        let lumen_radius = 0.5 * self.tube.inner_diameter - self.wall.thickness;
        let depth = f.coverage * 2.0 * c.radius;
        // The fluid model, and its coefficients for the report.
        let (fluid, (c_shear, c_block, ca, lin)): (Box<dyn FluidModel>, _) = match f.model {
            FluidKind::None => (Box::new(NoFluid), (0.0, 0.0, 0.0, 0.0)),
            FluidKind::Reduced => {
                let r = &f.reduced;
                let rf = ReducedFluid::new(ReducedFluidParams {
                    shape,
                    lumen_radius,
                    depth,
                    density: f.density,
                    viscosity: f.viscosity,
                    gas_density: f.gas_density,
                    gravity: f.gravity,
                    film_thickness: r.film_thickness,
                    back_flow: r.back_flow,
                    form_drag: r.form_drag,
                    added_mass_coefficient: r.added_mass_coefficient,
                    shear_coefficient: r.shear_coefficient,
                    blockage_coefficient: r.blockage_coefficient,
                })
                .map_err(|e| {
                    CaseError::Inconsistent(format!("fluid.coverage = {}: {e}", f.coverage))
                })?;
                let coeffs = (rf.c_shear, rf.c_block, rf.ca, rf.linear_drag());
                (Box::new(rf), coeffs)
            }
            // the CFD has no closed-form coefficients: reported as null
            FluidKind::Cfd => (external(self)?, (f64::NAN, f64::NAN, f64::NAN, f64::NAN)),
        };
        let buoyancy = fluid.vertical_force();
        let normal_load = c.total_mass * f.gravity - buoyancy;

        // Drive.
        let t_act = self.time.settle;
        let pwm = Pwm {
            frequency: self.drive.frequency,
            duty: self.drive.duty,
            phase: self.drive.phase,
            start: t_act,
            stop: t_act + self.time.actuation,
        };
        let magnet = self.calibrated_magnet();
        let coil = self.solenoid();
        let (law, amplitude, source) = match self.drive.mode {
            DriveMode::Prescribed => (
                ForceLaw::Constant(self.drive.amplitude),
                self.drive.amplitude,
                "prescribed amplitude (drive.amplitude)".to_string(),
            ),
            DriveMode::CoilFollowing => {
                let a =
                    magnet.axial_force(&coil, self.coil.axial_offset, self.coil.vertical_offset);
                (
                    ForceLaw::Constant(a),
                    a,
                    self.coil_source("coil kept at a fixed offset"),
                )
            }
            DriveMode::CoilFixed => {
                let x0 = self.coil.axial_offset;
                let reach = 0.2_f64.max(self.tube.length);
                let lo = ThickSolenoid::with_quadrature(
                    coil.inner_radius,
                    coil.outer_radius,
                    coil.width,
                    coil.turns,
                    coil.current,
                    2,
                    5,
                );
                let table = ForceTable::new(
                    magnet,
                    lo,
                    self.coil.vertical_offset,
                    x0 - 0.05,
                    x0 + reach,
                    1201,
                );
                let a = magnet.axial_force(&coil, x0, self.coil.vertical_offset);
                (
                    ForceLaw::FixedCoil {
                        table: Box::new(table),
                        initial_offset: x0,
                    },
                    a,
                    self.coil_source("coil fixed in space; amplitude at the initial pose"),
                )
            }
        };
        let drive = Drive { pwm, law };

        let mr = m_magnet * m_shell / (m_magnet + m_shell);
        let stop = |s: &StopSpec| Stop {
            gap: s.gap,
            stiffness: s.stiffness,
            damping: restitution_damping(s.restitution, s.stiffness, mr),
        };
        let front = stop(&self.constraints.front);
        let back = stop(&self.constraints.back);
        let system = System {
            m_magnet,
            m_shell,
            m_added: fluid.added_mass(),
            k: self.spring.stiffness,
            c: self.spring.damping,
            y0: self.spring.rest_offset,
            front,
            back,
            friction: Coulomb {
                kinetic: self.friction.kinetic,
                static_: self.friction.static_,
            },
            normal_load,
            drive,
        };
        let w = &self.wall;
        let wall = WallContact::new(WallModel {
            e_i: w.e_i,
            e_inf: w.e_inf,
            eta_i: w.eta_i,
            poisson: w.poisson,
            thickness: w.thickness,
            r_eff: WallModel::conformal_radius(c.radius, lumen_radius),
            contact_length: shape.cylinder_length,
        });
        // Step cap: a twentieth of the shortest contact period (stops or spring).
        let period = |k: f64, m: f64| 2.0 * std::f64::consts::PI * (m / k).sqrt();
        let max_step = (period(front.stiffness, mr).min(period(back.stiffness, mr)) / 20.0)
            .min(period(self.spring.stiffness, m_magnet) / 50.0)
            .min(0.05 / self.drive.frequency)
            .min(self.output.interval);
        let config = RunConfig {
            settle_time: self.time.settle,
            actuation_time: self.time.actuation,
            output_interval: self.output.interval,
            rtol: self.time.rtol,
            event_tolerance: self.time.event_tolerance,
            max_step,
        };
        let derived = Derived {
            shell_mass: m_shell,
            magnet_mass: m_magnet,
            capsule_volume: shape.volume(),
            submerged_volume: shape.submerged_volume(depth),
            liquid_depth: depth,
            buoyancy,
            normal_load,
            friction_limit: self.friction.static_ * normal_load,
            drive_amplitude: amplitude,
            drive_source: source,
            magnetisation: magnet.magnetisation,
            mean_pull: amplitude * self.drive.duty,
            added_mass: fluid.added_mass(),
            linear_drag: lin,
            shear_coefficient: c_shear,
            blockage_coefficient: c_block,
            added_mass_coefficient: ca,
            magnet_natural_frequency: (self.spring.stiffness / m_magnet).sqrt()
                / (2.0 * std::f64::consts::PI),
        };
        Ok(Assembled {
            system,
            fluid,
            wall,
            config,
            derived,
        })
    }

    /// Assembles the models and runs the case: the raw output, the derived inputs and
    /// the fluid model's name. `progress` receives the fraction done.
    pub fn simulate(
        &self,
        progress: &mut dyn FnMut(f64),
    ) -> Result<(crate::simulation::RunOutput, Derived, String), RunError> {
        self.simulate_with(progress, &|c: &Case| c.assemble().map(|a| a.fluid))
    }

    /// [`Case::simulate`] with an external fluid model (see [`Case::assemble_with`]).
    pub fn simulate_with(
        &self,
        progress: &mut dyn FnMut(f64),
        external: &ExternalFluid<'_>,
    ) -> Result<(crate::simulation::RunOutput, Derived, String), RunError> {
        let mut skip = |_: &crate::simulation::Checkpoint| Ok(());
        let mut ctl = crate::simulation::RunControl {
            checkpoint_every: None,
            on_checkpoint: &mut skip,
            resume: None,
            stop_after: None,
        };
        self.simulate_controlled(progress, external, &mut ctl)
    }

    /// [`Case::simulate_with`] with checkpoints, or continued from one (`ctl`).
    pub fn simulate_controlled(
        &self,
        progress: &mut dyn FnMut(f64),
        external: &ExternalFluid<'_>,
        ctl: &mut crate::simulation::RunControl,
    ) -> Result<(crate::simulation::RunOutput, Derived, String), RunError> {
        let mut a = self.assemble_with(external)?;
        let out = crate::simulation::run_with(
            &mut a.system,
            a.fluid.as_mut(),
            &mut a.wall,
            &a.config,
            progress,
            ctl,
        )?;
        Ok((out, a.derived, a.fluid.name().to_string()))
    }

    fn coil_source(&self, what: &str) -> String {
        match self.drive.calibrate_to {
            Some(f) => format!(
                "Biot-Savart force, {what}, magnetisation calibrated to {f} N at the initial pose"
            ),
            None => format!("Biot-Savart force, {what}"),
        }
    }
}

/// Damping \[N s/m\] of a Kelvin-Voigt contact of stiffness k between bodies of reduced
/// mass m that gives restitution e: zeta = -ln e / sqrt(pi^2 + ln^2 e),
/// c = 2 zeta sqrt(k m). (Exact for the linear contact; release at zero force makes
/// the realised restitution slightly higher.)
pub fn restitution_damping(e: f64, k: f64, m: f64) -> f64 {
    let l = e.ln();
    let zeta = -l / (std::f64::consts::PI.powi(2) + l * l).sqrt();
    2.0 * zeta * (k * m).sqrt()
}
