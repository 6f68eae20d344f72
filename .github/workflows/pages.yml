# Builds the release page (scripts/build-web.sh: trunk, wasm-bindgen, wasm-opt -Oz) and
# deploys it to GitHub Pages on every push to main, so that the app opens from a URL:
# https://<owner>.github.io/<repository>/ (with links such as #order=3&h=2e-5&v=0.02).
name: Pages

on:
  push:
    branches: [main]
  workflow_dispatch:

permissions:
  contents: read
  pages: write
  id-token: write

concurrency:
  group: pages
  cancel-in-progress: true

jobs:
  build:
    runs-on: ubuntu-latest
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@master
        with:
          toolchain: "1.95"
          targets: wasm32-unknown-unknown
      - uses: actions/setup-node@v4
        with:
          node-version: "20"
      - uses: Swatinem/rust-cache@v2
      - name: Tools built once (trunk, wasm-bindgen-cli)
        uses: actions/cache@v4
        with:
          path: |
            ~/.cargo/bin/trunk
            ~/.cargo/bin/wasm-bindgen
            ~/.cargo/bin/wasm-bindgen-test-runner
          key: web-tools-${{ runner.os }}-${{ hashFiles('Cargo.lock', 'scripts/web-tools.sh') }}
      - name: Build the release page
        # A project page lives under /<repository>/: the page's files are asked for there.
        run: PUBLIC_URL="/${{ github.event.repository.name }}/" ./scripts/build-web.sh
      - uses: actions/configure-pages@v5
      - uses: actions/upload-pages-artifact@v3
        with:
          path: dist

  deploy:
    needs: build
    runs-on: ubuntu-latest
    environment:
      name: github-pages
      url: ${{ steps.deployment.outputs.page_url }}
    steps:
      - id: deployment
        uses: actions/deploy-pages@v4
