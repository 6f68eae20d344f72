// hydroservo's service worker: after the first visit the page works with no network.
//
// Network first, so that a new build is used as soon as it is online; the cache when the
// network fails. The build (scripts/sw_precache.py, a Trunk post-build hook) writes the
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
