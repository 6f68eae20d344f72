//! The mystery servo in the Fit to data view: for a student, what the sensor is, the
//! runs left, "Record a run" (the hidden servo released from the controls' x0 under their
//! command, into the lab), "Submit the estimates" and then the verdict with the hidden
//! values; for a teacher, the making of the links, and the values at any time. The
//! mystery itself is the session's ([`crate::session::mystery`]).

use egui::Ui;

use super::error_label;
use crate::session::Settings;
use crate::session::fit::{FitView, MysteryLinks};
use crate::session::mystery::HiddenPlant;

/// The student's panel (with the teacher's reveal) when a mystery servo is open.
pub fn panel(ui: &mut Ui, f: &mut FitView, settings: &Settings) {
    let Some(m) = f.mystery().cloned() else {
        return;
    };
    ui.group(|ui| {
        ui.strong("Mystery servo");
        let hidden = match m.mystery.plant {
            HiddenPlant::Air { .. } => "backlash h and air ratio v are hidden (third order by v)",
            HiddenPlant::Third { .. } => "backlash h and K, T, ζ are hidden (third order)",
            HiddenPlant::Second { .. } => "backlash h and K, T are hidden (second order)",
        };
        ui.label(format!(
            "A servo whose {hidden}. Its sensor reads x with a noise of {:.3} µm (one σ), \
             rounded to {:.3} µm. Record runs with the controls' x0, command and duration, \
             fit them here, and submit the estimates: each is judged within its own \
             interval, and the hidden values are shown then.",
            m.mystery.noise * 1e6,
            m.mystery.resolution * 1e6,
        ));
        ui.horizontal_wrapped(|ui| {
            let can = m.left() > 0 && m.verdict.is_none() && !f.running();
            let record = ui
                .add_enabled(can, egui::Button::new("Record a run"))
                .on_hover_text(format!(
                    "The hidden servo from x0 = {:.1} µm over {:.1} ms, as its sensor gives it",
                    settings.x0 * 1e6,
                    settings.duration * 1e3
                ));
            crate::ui::hook::note_rect(ui.ctx(), "Record a run", record.rect);
            if record.clicked()
                && let Err(e) = f.record_mystery(settings)
            {
                f.say(e);
            }
            ui.label(format!("{} of {} runs left.", m.left(), m.mystery.budget));
            let ready = matches!(f.joint(), Some(Ok(_))) && m.verdict.is_none();
            let submit = ui
                .add_enabled(ready, egui::Button::new("Submit the estimates"))
                .on_hover_text("Judge the lab's fit of all the records against the hidden values");
            crate::ui::hook::note_rect(ui.ctx(), "Submit the estimates", submit.rect);
            if submit.clicked()
                && let Err(e) = f.submit()
            {
                f.say(e);
            }
            if m.teacher && !m.shown() {
                let b = ui
                    .button("Show the hidden values")
                    .on_hover_text("Opened with the teacher's key: show the values now");
                if b.clicked() {
                    f.reveal();
                }
            }
        });
        if let Some(n) = f.notice() {
            ui.colored_label(ui.visuals().warn_fg_color, n.to_string());
        }
        let m = f.mystery().cloned().unwrap_or(m);
        verdict(ui, &m);
        if ui
            .button("Leave the mystery servo")
            .on_hover_text("Its records stay in the lab")
            .clicked()
        {
            f.close_mystery();
        }
    });
}

/// The verdict with the hidden values, or (the teacher's) the values alone.
fn verdict(ui: &mut Ui, m: &crate::session::fit::MysteryLab) {
    if let Some(verdict) = &m.verdict {
        let right = verdict.iter().filter(|j| j.inside).count();
        ui.label(format!("{right} of {} estimates are right.", verdict.len()));
        super::table(
            ui,
            "mystery verdict",
            &[
                "parameter",
                "estimate",
                "judged within",
                "hidden value",
                "verdict",
            ],
            |ui| {
                for j in verdict {
                    let (scale, unit) = super::lab::shown(j.key, 1.0);
                    ui.label(j.key.name());
                    ui.label(
                        j.estimate
                            .map_or("–".into(), |e| format!("{:.6} {unit}", e * scale)),
                    );
                    ui.label(j.interval.map_or("not determined".into(), |(lo, hi)| {
                        format!("{:.6} – {:.6} {unit}", lo * scale, hi * scale)
                    }));
                    ui.label(format!("{:.6} {unit}", j.truth * scale));
                    if j.inside {
                        ui.colored_label(crate::ui::theme::right_colour(ui.visuals()), "right");
                    } else {
                        ui.colored_label(ui.visuals().warn_fg_color, "outside its interval");
                    }
                    ui.end_row();
                }
            },
        );
    } else if m.shown() {
        let truths: Vec<String> = (m.mystery.truths().iter())
            .map(|&(k, v)| {
                let (v, unit) = super::lab::shown(k, v);
                format!("{} = {v:.6} {unit}", k.name())
            })
            .collect();
        ui.label(format!("Hidden values (teacher): {}.", truths.join(", ")));
    }
}

/// The teacher's maker: a mystery of the servo the controls set.
pub fn maker(ui: &mut Ui, f: &mut FitView, settings: &Settings) {
    if f.mystery().is_some() {
        return;
    }
    ui.collapsing("Make a mystery servo for students", |ui| {
        ui.label(
            "The servo the controls set now (h and v, or K, T, ζ by hand) is hidden in a \
             link. Students record runs of it with a sensor of this noise and resolution, \
             within a budget, fit them and submit their estimates. The link shows no value, \
             but it is a sealed envelope, not a safe: the page's source is public and it \
             must decode the servo to simulate it.",
        );
        let mut k = f.maker().clone();
        ui.horizontal_wrapped(|ui| {
            let mut noise = k.noise * 1e6;
            let mut res = k.resolution * 1e6;
            ui.label("Noise");
            if ui
                .add(
                    egui::DragValue::new(&mut noise)
                        .range(0.0..=100.0)
                        .speed(0.01)
                        .suffix(" µm"),
                )
                .changed()
            {
                k.noise = noise * 1e-6;
            }
            ui.label("Resolution");
            if ui
                .add(
                    egui::DragValue::new(&mut res)
                        .range(0.0..=100.0)
                        .speed(0.01)
                        .suffix(" µm"),
                )
                .changed()
            {
                k.resolution = res * 1e-6;
            }
            ui.label("Runs");
            ui.add(egui::DragValue::new(&mut k.budget).range(1..=100));
            ui.label("Teacher's key");
            ui.add(egui::TextEdit::singleline(&mut k.key).desired_width(120.0))
                .on_hover_text("Your link carries it; it shows you the values");
        });
        if k != *f.maker() {
            f.set_maker(k);
        }
        if ui.button("Make the links").clicked() {
            // Any number that varies makes another code of the same servo.
            let nonce = ui.input(|i| i.time).to_bits() ^ ui.ctx().cumulative_pass_nr();
            f.make_mystery(settings, nonce);
        }
        match f.made() {
            Some(Ok(MysteryLinks { student, teacher })) => {
                for (who, link) in [
                    ("Students' link", student),
                    ("Your link (with the key)", teacher),
                ] {
                    ui.horizontal_wrapped(|ui| {
                        let url = crate::ui::web::page_url(link);
                        ui.label(format!("{who}:"));
                        ui.monospace(&url);
                        if ui
                            .button("Copy")
                            .on_hover_text(format!("Copy the {}", who.to_lowercase()))
                            .clicked()
                        {
                            ui.ctx().copy_text(url);
                        }
                    });
                }
            }
            Some(Err(e)) => error_label(ui, &e.to_string()),
            None => {}
        }
    });
}
