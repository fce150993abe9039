//! SIGINT and SIGTERM during a render: the first asks the render to stop after the pass in
//! flight, the second to stop at once (both still write the image and a checkpoint), a
//! third exits immediately.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};

/// Set by the first signal: stop after the pass in flight.
pub static STOP: AtomicBool = AtomicBool::new(false);
/// Set by the second signal: stop the pass in flight at the next pixel.
pub static ABORT: AtomicBool = AtomicBool::new(false);
static COUNT: AtomicU32 = AtomicU32::new(0);

/// Install the handler (once per process; later calls do nothing).
pub fn install() {
    static INSTALLED: AtomicBool = AtomicBool::new(false);
    if INSTALLED.swap(true, Ordering::SeqCst) {
        return;
    }
    // On a terminal the message starts on a fresh line, below the progress bar and the ^C.
    let nl = if std::io::stderr().is_terminal() {
        "\n"
    } else {
        ""
    };
    let result = ctrlc::set_handler(move || match COUNT.fetch_add(1, Ordering::SeqCst) {
        0 => {
            STOP.store(true, Ordering::SeqCst);
            say!(
                "{nl}weft: interrupted: finishing the pass in flight, then writing the image and a checkpoint (interrupt again to stop at once)"
            );
        }
        1 => {
            STOP.store(true, Ordering::SeqCst);
            ABORT.store(true, Ordering::SeqCst);
            say!("{nl}weft: interrupted again: stopping now and writing the checkpoint");
        }
        _ => {
            say!("{nl}weft: interrupted three times: exiting without writing");
            std::process::exit(130);
        }
    });
    if let Err(e) = result {
        say!(
            "weft: warning: cannot catch interrupts ({e}); an interrupt will lose the pass in flight"
        );
    }
}
