// hydroservo's service worker: after the first visit the page works with no network.
//
// Network first for the page and its files of fixed names, so that a new build is used as
// soon as it is online; the cache when the network fails. The build's files whose names
// carry their content's hash come from the cache first (below). The build (scripts/sw_precache.py, a Trunk post-build hook) writes the
// list of the page's files and a cache name that changes with them; old caches are
// deleted when a new worker takes over.
const CACHE = "hydroservo-dev";
const FILES = ["./", "./index.html"];

self.addEventListener("install", (event) => {
    event.waitUntil(
        caches.open(CACHE).then((cache) => cache.addAll(FILES)).then(() => self.skipWaiting())
    );
});

self.addEventListener("activate", (event) => {
    event.waitUntil(
        caches.keys()
            .then((keys) => Promise.all(
                keys.filter((k) => k.startsWith("hydroservo-") && k !== CACHE)
                    .map((k) => caches.delete(k))
            ))
            .then(() => self.clients.claim())
    );
});

self.addEventListener("fetch", (event) => {
    const request = event.request;
    if (request.method !== "GET" || new URL(request.url).origin !== self.location.origin) {
        return;
    }
    // The build's own files carry a hash of their content in their names (Trunk's
    // hydroservo-<hash>.js and _bg.wasm, favicon-<hash>.png): they never change, so they
    // come from the cache when it has them. A repeat visit then neither fetches the 3.9 MB
    // wasm again nor stores it again while the app starts.
    if (/-[0-9a-f]{16}(_bg)?\.[a-z]+$/.test(new URL(request.url).pathname)) {
        event.respondWith(
            caches.match(request).then((hit) => hit || fetch(request).then((response) => {
                if (response.ok) {
                    const copy = response.clone();
                    event.waitUntil(caches.open(CACHE).then((cache) => cache.put(request, copy)));
                }
                return response;
            }))
        );
        return;
    }
    event.respondWith(
        fetch(request)
            .then((response) => {
                if (response.ok) {
                    const copy = response.clone();
                    event.waitUntil(caches.open(CACHE).then((cache) => cache.put(request, copy)));
                }
                return response;
            })
            .catch(() => caches.match(request, { ignoreSearch: true })
                .then((hit) => hit
                    || (request.mode === "navigate" ? caches.match("./index.html") : undefined))
                .then((hit) => hit || Response.error()))
    );
});
