// The page's loader (Trunk.toml's pattern_script calls `start` with wasm-bindgen's `init`
// and the wasm's address).
//
// It fetches the wasm itself, so that the skeleton's progress bar (index.html) can count
// the bytes as they arrive: the response is teed (`clone()`), one branch counted, the
// response itself given to wasm-bindgen's `init`, which compiles it while it streams with
// `WebAssembly.instantiateStreaming`. Because that response is the network's (or the
// offline cache's), with its address, the browser may keep the compiled code for the next
// visit. Then "Starting hydroservo…" until the app's first frame covers the skeleton (the
// app removes it). A failure (no connection, a missing file, a wasm that does not
// compile) is said in the skeleton's status line, which index.html then shows large.
// Whether the module started.

export async function start(init, wasm) {
    const bar = document.getElementById("skeleton_progress");
    const status = document.getElementById("loading_text");
    const say = (text) => {
        if (status) {
            status.textContent = text;
        }
    };
    let response;
    try {
        response = await fetch(wasm);
        if (!response.ok) {
            throw new Error(`${wasm}: HTTP ${response.status} ${response.statusText}`);
        }
    } catch (e) {
        say(`hydroservo could not be loaded (${e.message || e}). Check the connection and reload the page.`);
        console.error("hydroservo could not be loaded:", e);
        return false;
    }
    const total = Number(response.headers.get("Content-Length")) || 0;
    if (response.body) {
        count(response.clone().body.getReader(), total, bar, say);
    }
    try {
        await init({ module_or_path: response });
        return true;
    } catch (e) {
        say(`hydroservo could not start (${e.message || e}). Reload the page; if it fails again, the browser may lack WebAssembly.`);
        console.error("hydroservo could not start:", e);
        return false;
    }
}

// Counts the bytes read from `reader` into the bar and the status line; "starting" once
// they have all arrived. `total` is 0 when the server did not say (or compressed them).
async function count(reader, total, bar, say) {
    const mb = (n) => (n / 1e6).toFixed(1);
    let got = 0;
    try {
        for (;;) {
            const { done, value } = await reader.read();
            if (done) {
                break;
            }
            got += value.byteLength;
            const known = total > 0 && got <= total;
            if (bar && known) {
                bar.value = got / total;
            }
            say(known ? `Loading hydroservo… ${mb(got)} of ${mb(total)} MB`
                : `Loading hydroservo… ${mb(got)} MB`);
        }
    } catch (e) {
        // The other branch, the one compiled, says what failed.
        return;
    }
    if (bar) {
        bar.value = 1;
    }
    say("Starting hydroservo…");
}
