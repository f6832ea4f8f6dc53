// A static file server with HTTP Range requests (Foxglove's remote-file reader needs them).
//   node serve.js ROOT PORT
const http = require("http"), fs = require("fs"), path = require("path");
const root = path.resolve(process.argv[2]), port = +process.argv[3];
const types = { ".html": "text/html", ".js": "application/javascript", ".json": "application/json",
  ".wasm": "application/wasm", ".png": "image/png", ".ttf": "font/ttf", ".woff2": "font/woff2",
  ".mcap": "application/octet-stream" };
http.createServer((req, res) => {
  let p = path.join(root, decodeURIComponent(new URL(req.url, "http://x").pathname));
  if (!p.startsWith(root)) { res.writeHead(403); return res.end(); }
  if (fs.existsSync(p) && fs.statSync(p).isDirectory()) p = path.join(p, "index.html");
  if (!fs.existsSync(p)) { res.writeHead(404); return res.end("not found"); }
  const size = fs.statSync(p).size;
  const head = { "Content-Type": types[path.extname(p)] || "application/octet-stream",
    "Accept-Ranges": "bytes", "Access-Control-Allow-Origin": "*", "Access-Control-Allow-Headers": "*",
    "Access-Control-Expose-Headers": "*", "Cache-Control": "no-store" };
  if (req.method === "OPTIONS") { res.writeHead(204, head); return res.end(); }
  const m = /bytes=(\d*)-(\d*)/.exec(req.headers.range || "");
  if (m) {
    const start = m[1] === "" ? size - +m[2] : +m[1];
    const end = m[1] === "" || m[2] === "" ? size - 1 : Math.min(+m[2], size - 1);
    res.writeHead(206, { ...head, "Content-Range": `bytes ${start}-${end}/${size}`, "Content-Length": end - start + 1 });
    if (req.method === "HEAD") return res.end();
    return fs.createReadStream(p, { start, end }).pipe(res);
  }
  res.writeHead(200, { ...head, "Content-Length": size });
  if (req.method === "HEAD") return res.end();
  fs.createReadStream(p).pipe(res);
}).listen(port, "127.0.0.1", () => console.log(`serving ${root} on ${port}`));
