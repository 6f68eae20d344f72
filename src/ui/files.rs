//! Every file that arrives in the app comes through here: dropped on the window, or chosen
//! in a file dialog (natively the system's, through rfd; on the page the browser's own
//! chooser). Natively a file is read at once; the browser reads it asynchronously, so it
//! arrives in a later frame. Each becomes a [`session::file::Arrived`] with its kind and
//! its bytes or a typed reason they could not be read, and waits here until the app hands
//! it to the session ([`arrived`], then [`crate::session::Session::receive`]), which loads
//! it, imports it or says why not. (Pasted text goes to the session at once.)
//!
//! [`session::file::Arrived`]: crate::session::file::Arrived

use std::sync::Arc;

use egui::mutex::Mutex;

use crate::session::file::{Arrived, FileKind, ReadError};

/// Files read and waiting to be taken in.
type Inbox = Arc<Mutex<Vec<Arrived>>>;

fn inbox(ctx: &egui::Context) -> Inbox {
    ctx.data_mut(|d| {
        d.get_temp_mut_or_default::<Inbox>(egui::Id::unique("hydroservo::files::inbox"))
            .clone()
    })
}

/// The name of a file dropped on the window (its path's last part: on the web, the path
/// is the name).
fn dropped_name(f: &egui::DroppedFileHandle) -> String {
    f.path().file_name().map_or_else(
        || "the file".to_owned(),
        |n| n.to_string_lossy().into_owned(),
    )
}

/// Reads the files dropped on the window this frame (their kind by their names), into the
/// files waiting.
pub fn take_dropped(ctx: &egui::Context) {
    let inbox = inbox(ctx);
    for f in ctx.input(|i| i.raw.dropped_files.clone()) {
        let name = dropped_name(&f);
        let kind = FileKind::of_name(&name);
        #[cfg(not(target_arch = "wasm32"))]
        {
            // A file too large for its kind is not read (see FileKind::max_bytes).
            let size = std::fs::metadata(f.path()).map_or(0, |m| m.len());
            let contents = kind
                .check_size(size)
                .and_then(|()| f.bytes().map_err(ReadError::Unreadable));
            inbox.lock().push(Arrived {
                name,
                kind,
                contents,
            });
        }
        #[cfg(target_arch = "wasm32")]
        {
            let (inbox, ctx) = (inbox.clone(), ctx.clone());
            let size = f.web_file().map_or(0.0, |w| w.size()) as u64;
            wasm_bindgen_futures::spawn_local(async move {
                let contents = match kind.check_size(size) {
                    Ok(()) => f.bytes_async().await.map_err(ReadError::Unreadable),
                    Err(e) => Err(e),
                };
                inbox.lock().push(Arrived {
                    name,
                    kind,
                    contents,
                });
                ctx.request_repaint();
            });
        }
    }
}

/// The files that have arrived since the last call, oldest first.
pub fn arrived(ctx: &egui::Context) -> Vec<Arrived> {
    std::mem::take(&mut *inbox(ctx).lock())
}

/// The file dialog's filter of a kind: its name and the endings it shows.
fn filter(kind: FileKind) -> (&'static str, &'static [&'static str]) {
    match kind {
        FileKind::Record => ("CSV", &FileKind::RECORD_EXTENSIONS),
        FileKind::Scenes => ("Scene file (JSON)", &["json"]),
    }
}

/// Opens the platform's file chooser for a file of `kind`; the file chosen arrives with
/// the others ([`arrived`]), as that kind whatever its name. Nothing arrives if the user
/// cancels.
pub fn choose(ctx: &egui::Context, kind: FileKind) {
    let (label, endings) = filter(kind);
    #[cfg(not(target_arch = "wasm32"))]
    {
        let title = match kind {
            FileKind::Record => "Open a measured response",
            FileKind::Scenes => "Import a scene file",
        };
        let picked = rfd::FileDialog::new()
            .set_title(title)
            .add_filter(label, endings)
            .pick_file();
        if let Some(path) = picked {
            let name = path.file_name().map_or_else(
                || "the file".to_owned(),
                |n| n.to_string_lossy().into_owned(),
            );
            let size = std::fs::metadata(&path).map_or(0, |m| m.len());
            let contents = kind.check_size(size).and_then(|()| {
                std::fs::read(&path).map_err(|e| ReadError::Unreadable(e.to_string()))
            });
            inbox(ctx).lock().push(Arrived {
                name,
                kind,
                contents,
            });
        }
    }
    #[cfg(target_arch = "wasm32")]
    {
        let _ = label;
        let mime = match kind {
            FileKind::Record => "text/csv,text/plain",
            FileKind::Scenes => "application/json",
        };
        let accept: Vec<String> = endings.iter().map(|e| format!(".{e}")).collect();
        let accept = format!("{},{mime}", accept.join(","));
        let (inbox, ctx) = (inbox(ctx), ctx.clone());
        super::web::choose_file(&accept, kind, move |name, contents| {
            inbox.lock().push(Arrived {
                name,
                kind,
                contents,
            });
            ctx.request_repaint();
        });
    }
}

// Reads files from disk: native only.
#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
    use super::*;

    /// A file dropped on the window, as eframe reports it natively.
    #[derive(Debug)]
    struct OnDisk(std::path::PathBuf);

    impl egui::DroppedFile for OnDisk {
        fn path(&self) -> &std::path::Path {
            &self.0
        }

        fn bytes(&self) -> Result<Vec<u8>, String> {
            std::fs::read(&self.0).map_err(|e| e.to_string())
        }
    }

    /// Contract: a file dropped natively is read at once, its kind by its name, and taken
    /// once; a path that cannot be read arrives with the system's reason.
    #[test]
    fn dropped_files_arrive_once_with_their_kind() {
        let dir = std::env::temp_dir().join(format!("hydroservo-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let csv = dir.join("run.CSV");
        std::fs::write(&csv, "t,x\n").unwrap();
        let missing = dir.join("gone.json");
        let ctx = egui::Context::default();
        let input = egui::RawInput {
            dropped_files: vec![Arc::new(OnDisk(csv)), Arc::new(OnDisk(missing))],
            ..Default::default()
        };
        let mut out = ctx.run_ui(input, |ui| take_dropped(ui.ctx()));
        out.textures_delta.clear();
        let got = arrived(&ctx);
        assert_eq!(got.len(), 2);
        assert_eq!(
            (got[0].name.as_str(), got[0].kind),
            ("run.CSV", FileKind::Record)
        );
        assert_eq!(got[0].contents, Ok(b"t,x\n".to_vec()));
        assert_eq!(
            (got[1].name.as_str(), got[1].kind),
            ("gone.json", FileKind::Scenes)
        );
        assert!(
            matches!(&got[1].contents, Err(ReadError::Unreadable(why)) if !why.is_empty()),
            "{:?}",
            got[1].contents
        );
        assert!(arrived(&ctx).is_empty());
        std::fs::remove_dir_all(&dir).ok();
    }
}
