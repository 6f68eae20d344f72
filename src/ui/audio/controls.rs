//! Listen's controls in the top bar: the toggle, and the Sound menu (what is heard, the
//! slowing with what it does to the pitch, the volume, the WAV of the run).

use egui::Ui;

use super::Audio;
use crate::session::Session;
use crate::session::listen::{self, ListenPrefs};
use crate::sound::{MAX_SPEED, Signal};
use crate::ui::export::{self, Note};
use crate::ui::popup::menu;

/// The WAV export's rate (Hz): the CLI's default, whatever the output's.
const WAV_RATE: u32 = 48_000;

/// The Listen toggle, the Sound menu, and why nothing is heard when nothing is; in the
/// projector look, a large sound state that a hall can read.
pub fn listen_controls(ui: &mut Ui, session: &mut Session, audio: &Audio, note: &Note) {
    let mut prefs = *session.view().prefs();
    let on = prefs.listen.on;
    let label = if prefs.projector && on {
        egui::RichText::new("SOUND ON").heading().strong()
    } else if prefs.projector {
        egui::RichText::new("Listen").heading()
    } else {
        egui::RichText::new("Listen")
    };
    let toggle = ui.toggle_value(&mut prefs.listen.on, label);
    crate::ui::hook::note_rect(ui.ctx(), "Listen", toggle.rect);
    toggle.on_hover_text(
        "Hear the run: the piston's displacement (or its acceleration) as sound, at real \
             time or slowed. A limit cycle hums at its own frequency.",
    );
    menu(ui, "Sound", &mut |ui| {
        sound_menu(ui, session, &mut prefs.listen, note);
    })
    .on_hover_text("What is heard, the slowing, the volume, and the run as a WAV file");
    if let Some(why) = audio.why_silent(prefs.listen.on) {
        ui.label(egui::RichText::new(why).small());
    } else if prefs.listen.on
        && let Some(at) = session
            .view()
            .sound_kept()
            .and_then(|s| s.as_ref().ok()?.faded_at)
    {
        ui.label(
            egui::RichText::new(format!(
                "The run diverges: its sound fades out at {at:.2} s"
            ))
            .small(),
        );
    }
    session.set_prefs(prefs);
}

fn sound_menu(ui: &mut Ui, session: &Session, listen: &mut ListenPrefs, note: &Note) {
    ui.label("Heard");
    ui.radio_value(&mut listen.quantity, Signal::X, "Displacement x");
    ui.radio_value(
        &mut listen.quantity,
        Signal::Z,
        "Acceleration ẍ (an accelerometer)",
    );
    ui.separator();
    ui.add(
        egui::Slider::new(&mut listen.slowing, 1.0..=MAX_SPEED)
            .logarithmic(true)
            .text("times slower"),
    )
    .on_hover_text("1 is real time: 1 s simulated is 1 s of sound");
    let pitch = if listen.slowing > 1.0 {
        format!("The pitch falls {:.3}-fold", listen.slowing)
    } else {
        "Real time: the pitch is the loop's own".to_owned()
    };
    ui.label(egui::RichText::new(pitch).small());
    ui.add(egui::Slider::new(&mut listen.volume, 0.0..=1.0).text("Volume"));
    ui.separator();
    if ui
        .button("WAV of this run")
        .on_hover_text("The sound as a 16-bit PCM WAV at 48 kHz, the samples Listen plays")
        .clicked()
    {
        let settings = *session.bench().settings();
        let mode = session.view().prefs().mode;
        let file = "hydroservo-run.wav";
        let saved = listen::sound_of(&settings, listen, mode, WAV_RATE)
            .and_then(|sound| {
                let mut out = std::io::Cursor::new(Vec::new());
                sound.write_wav(&mut out)?;
                Ok(out.into_inner())
            })
            .map_err(|e| e.to_string())
            .and_then(|bytes| {
                export::save_bytes(file, &bytes, "audio/wav").map_err(|e| e.to_string())
            });
        *note.lock() = Some(match saved {
            Ok(place) => format!("Saved {file}: {place}"),
            Err(e) => format!("{file} failed: {e}"),
        });
    }
}
