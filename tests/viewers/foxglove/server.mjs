// Minimal static file server on 127.0.0.1 with HTTP Range support (Foxglove's remote-file data
// source needs `Accept-Ranges: bytes` and 206 answers). `routes` maps a URL prefix to a file or folder.
import fs from "node:fs";
import http from "node:http";
import path from "node:path";

const TYPES = {
  ".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8", ".mjs": "text/javascript; charset=utf-8",
  ".json": "application/json", ".wasm": "application/wasm", ".css": "text/css", ".png": "image/png",
  ".svg": "image/svg+xml", ".woff": "font/woff", ".woff2": "font/woff2", ".ttf": "font/ttf", ".mcap": "application/octet-stream",
};

function resolve(routes, urlPath) {
  for (const [prefix, target] of Object.entries(routes)) {
    if (urlPath === prefix) return target;
    if (prefix.endsWith("/") && urlPath.startsWith(prefix)) {
      const file = path.join(target, urlPath.slice(prefix.length));
      return file.startsWith(target) ? file : undefined; // no escaping the folder
    }
  }
  return undefined;
}

/** Starts the server on a free port; resolves to { server, port, requests } (requests: [status, path] log). */
export function serve(routes) {
  const requests = [];
  const server = http.createServer((req, res) => {
    const urlPath = decodeURIComponent(new URL(req.url, "http://127.0.0.1").pathname);
    const file = resolve(routes, urlPath);
    let st;
    try {
      st = file && fs.statSync(file);
    } catch {}
    if (!st || !st.isFile()) {
      requests.push([404, urlPath]);
      res.writeHead(404, { "content-type": "text/plain" }).end("not found");
      return;
    }
    const headers = {
      "content-type": TYPES[path.extname(file)] ?? "application/octet-stream",
      "accept-ranges": "bytes", "cache-control": "no-store", "last-modified": st.mtime.toUTCString(),
    };
    let start = 0, end = st.size - 1, status = 200;
    const m = /^bytes=(\d*)-(\d*)$/.exec(req.headers.range ?? "");
    if (m) {
      if (m[1] === "") start = Math.max(0, st.size - Number(m[2]));
      else { start = Number(m[1]); if (m[2] !== "") end = Math.min(end, Number(m[2])); }
      if (start > end || start >= st.size) {
        requests.push([416, urlPath]);
        res.writeHead(416, { "content-range": `bytes */${st.size}` }).end();
        return;
      }
      status = 206;
      headers["content-range"] = `bytes ${start}-${end}/${st.size}`;
    }
    headers["content-length"] = end - start + 1;
    requests.push([status, urlPath]);
    res.writeHead(status, headers);
    if (req.method === "HEAD") return res.end();
    const stream = fs.createReadStream(file, { start, end });
    stream.on("error", () => res.destroy());
    res.on("close", () => stream.destroy()); // the client may abort (Foxglove cancels its first GET)
    stream.pipe(res);
  });
  return new Promise((ok, fail) => {
    server.on("error", fail);
    server.listen(0, "127.0.0.1", () => ok({ server, port: server.address().port, requests }));
  });
}
