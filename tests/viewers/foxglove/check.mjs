#!/usr/bin/env node
// Opens a skyfleet MCAP recording in the real Foxglove Studio (@foxglove/studio-base 1.48.0 web
// bundle) in headless Chromium, with the given layout, and checks what a person would see:
//  - the data source's start (and end) time, as shown in the "Data source" sidebar, is the
//    recording's first message time and lies in --expect-year;
//  - the sidebar's "Problems" list is empty;
//  - every panel of the layout (iterating its configById) shows data, read from the DOM.
// Prints one JSON object on stdout; exit 0 when all checks hold, 1 when one fails, 2 on bad usage.
//   node tests/viewers/foxglove/check.mjs --mcap F.mcap --layout L.json --screenshot OUT.png [--timeout-s 90]
import fs from "node:fs";
import os from "node:os";
import path from "node:path";
import { parseArgs } from "node:util";
import { depPath, here, requireDep } from "./deps.mjs";
import { serve } from "./server.mjs";

const { chromium } = requireDep("playwright-core");
const { McapIndexedReader } = requireDep("@mcap/core");
const { FileHandleReadable } = requireDep("@mcap/nodejs");
const { loadDecompressHandlers } = requireDep("@mcap/support");

const { values: args } = parseArgs({
  options: {
    mcap: { type: "string" }, layout: { type: "string" }, screenshot: { type: "string" },
    "timeout-s": { type: "string", default: "90" }, "expect-year": { type: "string", default: "2026" },
    chromium: { type: "string", default: process.env.SKYFLEET_CHROMIUM || "/usr/bin/chromium" },
    "dump-dom": { type: "string" }, // debugging: write the final DOM here
  },
});
if (!args.mcap || !args.layout || !args.screenshot) {
  console.error("usage: check.mjs --mcap FILE.mcap --layout LAYOUT.json --screenshot OUT.png [--timeout-s 90] [--expect-year 2026]");
  process.exit(2);
}
const t0 = Date.now();
const deadline = t0 + Number(args["timeout-s"]) * 1000;
const seconds = (t = Date.now()) => Math.round((t - t0) / 100) / 10;
setTimeout(() => { // last resort if the browser hangs: still one JSON object and a failure
  console.log(JSON.stringify({ ok: false, failures: [`harness hung: killed ${args["timeout-s"]} + 30 s after start`] }));
  process.exit(1);
}, (Number(args["timeout-s"]) + 30) * 1000).unref();
let layout;
try {
  layout = JSON.parse(fs.readFileSync(args.layout, "utf8"));
  fs.accessSync(args.mcap, fs.constants.R_OK);
} catch (e) {
  console.log(JSON.stringify({ ok: false, failures: [`bad input: ${e.message}`], mcap: args.mcap, layout: args.layout }));
  process.exit(2);
}
const rec = await readSummary(args.mcap);
// The panels to check: those of configById that the layout tree places on screen.
const inTree = (node) => (typeof node === "string" ? [node] : node ? [...inTree(node.first), ...inTree(node.second)] : []);
const shown = new Set(inTree(layout.layout));
const panelIds = Object.keys(layout.configById ?? {}).filter((id) => shown.has(id));
const notShown = Object.keys(layout.configById ?? {}).filter((id) => !shown.has(id));

// ---- serve the page, the bundle, the layout and the recording on 127.0.0.1 ----
const { server, port } = await serve({
  "/index.html": path.join(here, "index.html"), "/page.js": path.join(here, "page.js"),
  "/layout.json": path.resolve(args.layout), "/rec/recording.mcap": path.resolve(args.mcap),
  "/studio/": depPath("@foxglove/studio-base/assets"), "/react/": depPath("react"), "/react-dom/": depPath("react-dom"),
});
const origin = `http://127.0.0.1:${port}`;
const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), "skyfleet-foxglove-"));
const result = { ok: false, mcap: args.mcap, layout: args.layout };
let context;
try {
  context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: args.chromium, headless: true, viewport: { width: 1600, height: 1000 },
    args: [
      "--no-sandbox", "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist",
      "--disable-background-networking", "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-quic",
    ],
  });
  let blocked = 0;
  await context.route("**/*", (route) => {
    if (new URL(route.request().url()).hostname === "127.0.0.1") return route.continue();
    blocked++; // map tiles etc.: there is no network beyond this machine
    return route.abort();
  });
  const page = context.pages()[0] ?? (await context.newPage());
  const pageErrors = [];
  page.on("pageerror", (e) => pageErrors.push(String(e.message).slice(0, 300)));

  // Open at the end of the recording (&time=) so that time-windowed panels (Log, Raw Messages,
  // Table, 3D) show everything recorded, as after a person pressed play to the end.
  const url = new URL(`${origin}/index.html`);
  url.searchParams.set("ds", "remote-file");
  url.searchParams.set("ds.url", `${origin}/rec/recording.mcap`);
  url.searchParams.set("layoutId", "skyfleet-check");
  if (rec.endNs !== undefined) url.searchParams.set("time", nsToIso(rec.endNs, 9));
  await page.goto(url.href, { timeout: Math.max(1000, deadline - Date.now()) });

  // ---- poll the DOM until every check holds, the data source reports problems, or the deadline ----
  let seen, verdict, passedAt, problemsSince, problemsKey;
  for (;;) {
    await showProblemsTab(page);
    seen = await page.evaluate(inspectDom, panelIds);
    seen.threeD = {};
    for (const id of panelIds.filter((id) => panelType(id) === "3D"))
      seen.threeD[id] = await measure3D(page, id, layout.configById[id]);
    verdict = judge(seen);
    // Done when nothing is left that waiting could change, for 2 s in a row.
    if (verdict.settled && passedAt && Date.now() - passedAt >= 2000) break;
    passedAt = verdict.settled ? (passedAt ?? Date.now()) : undefined;
    const key = JSON.stringify(seen.problems);
    if (seen.problems.length === 0) problemsSince = undefined;
    else if (key !== problemsKey) problemsSince = Date.now();
    problemsKey = key;
    if (problemsSince && Date.now() - problemsSince > 5000) break; // a broken file: no need to wait longer
    if (Date.now() > deadline) {
      if (verdict.settled) break;
      verdict.failures.push(`timed out after ${args["timeout-s"]} s waiting for all checks to hold`);
      break;
    }
    await page.waitForTimeout(1000);
  }
  result.ready_s = seconds();
  result.webgl_renderer = await page.evaluate(() => { // which GL the 3D panel got (SwiftShader here)
    const gl = document.createElement("canvas").getContext("webgl2");
    return gl ? gl.getParameter(gl.getExtension("WEBGL_debug_renderer_info")?.UNMASKED_RENDERER_WEBGL ?? gl.RENDERER) : null;
  });
  const problems = seen.problems.length ? await problemDetails(page) : [];
  await page.screenshot({ path: args.screenshot, fullPage: true });
  if (args["dump-dom"]) fs.writeFileSync(args["dump-dom"], await page.content());
  const withError = (f) => { // add Foxglove's error line ("Error: Time range is too long…") to the failure
    const p = problems.find((p) => f === `Foxglove lists a problem: ${p.message}`);
    const err = p?.details?.split("\n").find((l) => l.startsWith("Error: ") && !l.includes(p.message));
    return err ? `${f} (${err})` : f;
  };
  Object.assign(result, {
    ok: verdict.ok, failures: verdict.failures.map(withError), start_time: seen.startIso ?? seen.startText ?? null,
    end_time: seen.endIso ?? seen.endText ?? null, recording: rec.info, problems, panels: verdict.panels,
    panels_not_in_layout_tree: notShown.length ? notShown : undefined,
    screenshot: args.screenshot, page_errors: pageErrors, blocked_requests: blocked,
  });
} catch (e) {
  result.ok = false;
  result.failures = [...(result.failures ?? []), `harness error: ${e?.stack ?? e}`];
} finally {
  await context?.close().catch(() => {});
  server.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
result.elapsed_s = seconds();
console.log(JSON.stringify(result, null, 1));
process.exit(result.ok ? 0 : 1);

// ---------------------------------------------------------------------------------------------

/** Topics, message counts and time range from the recording's summary (what the panels should show). */
async function readSummary(file) {
  const fh = await fs.promises.open(file, "r");
  try {
    const r = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(fh), decompressHandlers: await loadDecompressHandlers() });
    const counts = new Map(), schemas = new Map();
    for (const ch of r.channelsById.values()) {
      counts.set(ch.topic, (counts.get(ch.topic) ?? 0) + Number(r.statistics?.channelMessageCounts.get(ch.id) ?? 0n));
      schemas.set(ch.topic, r.schemasById.get(ch.schemaId)?.name);
    }
    const st = r.statistics;
    return {
      counts, schemas, startNs: st?.messageStartTime, endNs: st?.messageEndTime,
      info: { messages: Number(st?.messageCount ?? 0), topics: counts.size,
        start_time: st ? nsToIso(st.messageStartTime) : null, end_time: st ? nsToIso(st.messageEndTime) : null },
    };
  } catch (e) {
    return { counts: new Map(), schemas: new Map(), info: { error: `summary unreadable: ${e.message}` } };
  } finally {
    await fh.close();
  }
}

function nsToIso(ns, digits = 3) {
  const s = new Date(Number(ns / 1000000n)).toISOString();
  return digits === 3 ? s : s.replace(/\.\d+Z$/, "." + String(ns % 1000000000n).padStart(9, "0") + "Z");
}
function panelType(id) {
  return id.split("!")[0];
}
function topicOf(messagePath) { // "/aircraft/0000/state.altitude_m" -> "/aircraft/0000/state"
  return /^(\/?[^.[{]+)/.exec(messagePath ?? "")?.[1];
}

/** Selects the "Problems" tab of the Data source sidebar (opening the sidebar if needed). */
async function showProblemsTab(page) {
  const tab = page.getByRole("tab", { name: /^Problems/ });
  if ((await tab.count()) === 0) await page.locator('[data-sidebar-key="connection"]').click({ timeout: 2000 }).catch(() => {});
  if ((await tab.count()) > 0 && (await tab.first().getAttribute("aria-selected")) !== "true")
    await tab.first().click({ timeout: 2000 }).catch(() => {});
}

/** Opens each listed problem (Foxglove shows its tip and error in a dialog) and returns their texts. */
async function problemDetails(page) {
  const out = [];
  const items = page.locator('[role="tab"][aria-selected="true"]', { hasText: "Problems" }).locator("xpath=ancestor::div[contains(@class,'MuiTabs-root')]/..").locator("li");
  for (let i = 0; i < (await items.count()); i++) {
    const li = items.nth(i);
    const p = { message: (await li.innerText()).trim() };
    p.severity = (await li.locator('[data-testid="WarningAmberIcon"]').count()) ? "warn"
      : (await li.locator('[data-testid="ErrorOutlineOutlinedIcon"]').count()) ? "error" : "info";
    try {
      await li.locator('[role="button"]').click({ timeout: 2000 });
      const dialog = page.getByRole("dialog");
      await dialog.waitFor({ timeout: 2000 });
      p.details = (await dialog.innerText()).replace(/\s*\n\s*/g, "\n").trim().slice(0, 1500);
      await page.keyboard.press("Escape");
      await dialog.waitFor({ state: "detached", timeout: 2000 }).catch(() => {});
    } catch {}
    out.push(p);
  }
  return out;
}

/** Runs in the page: reads the data source info, the problems list and each panel's visible state. */
function inspectDom(ids) {
  const text = (el) => (el?.innerText ?? "").replace(/\s+/g, " ").trim();
  const field = (label) => {
    const o = [...document.querySelectorAll(".MuiTypography-overline")].find((e) => e.textContent.trim().toLowerCase() === label);
    return o ? text(o.nextElementSibling) : undefined;
  };
  const toIso = (s) => { // "2026-06-01 12:00:00.000 PM UTC" (timezone set to UTC by page.js)
    const m = /(\d{4}-\d\d-\d\d) (\d{1,2}):(\d\d):(\d\d)(\.\d+)? ?(AM|PM)?/.exec(s ?? "");
    if (!m) return undefined;
    let h = Number(m[2]) % (m[6] ? 12 : 24);
    if (m[6] === "PM") h += 12;
    return `${m[1]}T${String(h).padStart(2, "0")}:${m[3]}:${m[4]}${(m[5] ?? ".000").padEnd(4, "0").slice(0, 4)}Z`;
  };
  const out = { startText: field("start time"), endText: field("end time"), problems: [], panels: {} };
  out.startIso = toIso(out.startText);
  out.endIso = toIso(out.endText);
  const tab = [...document.querySelectorAll('[role="tab"]')].find((t) => /^Problems/.test(t.textContent.trim()));
  out.problemsTabSelected = tab?.getAttribute("aria-selected") === "true";
  if (out.problemsTabSelected)
    out.problems = [...tab.closest(".MuiTabs-root").parentElement.querySelectorAll("li")].map(text);
  const emptyStates = /Waiting for first GPS point|Waiting for next message|Waiting to diff|No topic selected/i;
  const errorStates = /encountered an error|Something went wrong/i;
  for (const id of ids) {
    const root = document.querySelector(`[data-testid="panel-mouseenter-container ${id}"]`);
    if (!root) { out.panels[id] = { rendered: false }; continue; }
    const header = root.querySelector("header");
    const body = text(root).replace(text(header), "").trim();
    const p = { rendered: true, title: text(header?.querySelector(".MuiTypography-root")) || undefined, empty_state: emptyStates.exec(body)?.[0],
      error_state: errorStates.exec(body) ? body.slice(0, 300) : undefined };
    switch (id.split("!")[0]) {
      case "Plot": // legend rows: name + current value (needs showLegend and showPlotValuesInLegend)
        p.legend = [...root.querySelectorAll('[class*="plotName"]')].map((n) => ({
          name: text(n), value: text(n.parentElement.querySelector('[class*="plotValue"]')) || null,
        }));
        break;
      case "map":
        p.leaflet = !!root.querySelector(".leaflet-container");
        p.shapes = root.querySelectorAll(".leaflet-overlay-pane path, .leaflet-overlay-pane canvas, .leaflet-marker-pane > *").length;
        break;
      case "RosOut": { // react-window list of log rows
        const list = root.querySelector('[style*="will-change"]');
        const rows = list ? [...list.firstElementChild.children].map(text).filter(Boolean) : [];
        Object.assign(p, { rows: rows.length, last_row: rows.at(-1)?.slice(0, 200) });
        break;
      }
      case "RawMessages":
        p.tree_nodes = root.querySelectorAll("li").length;
        p.single_value = text(root.querySelector("h1")) || undefined;
        break;
      case "Table":
        p.rows = root.querySelectorAll("tbody tr").length;
        break;
      case "3D":
        p.canvas = !!root.querySelector("canvas");
        break;
    }
    out.panels[id] = p;
  }
  return out;
}

/**
 * Screenshots the 3D panel's canvas (overlays hidden) and counts the pixels that are neither the
 * background nor a blend of it with a grid layer colour: the scene's data (poses, frame axes, …).
 */
async function measure3D(page, id, config) {
  const canvas = page.locator(`[data-testid="panel-mouseenter-container ${id}"] canvas`).first();
  if ((await canvas.count()) === 0) return { error: "no canvas" };
  const toggle = (hide) => page.evaluate(([id, hide]) => {
    const c = document.querySelector(`[data-testid="panel-mouseenter-container ${id}"] canvas`);
    if (c) for (const el of [...c.parentElement.children].filter((e) => e !== c).concat([...document.querySelectorAll('[role="tooltip"]')]))
      el.style.visibility = hide ? "hidden" : "";
  }, [id, hide]);
  let png;
  try {
    await toggle(true);
    const box = await canvas.boundingBox(); // a page clip: the canvas may be replaced meanwhile
    if (!box || box.width < 2 || box.height < 2) return { error: "canvas has no size" };
    png = await page.screenshot({ clip: box, timeout: 5000 });
  } catch (e) {
    return { error: String(e.message).split("\n")[0] };
  } finally {
    await toggle(false).catch(() => {});
  }
  const gridColors = Object.values(config.layers ?? {}).filter((l) => l.layerId === "foxglove.Grid").map((l) => l.color ?? "#248eff");
  return page.evaluate(async ([b64, gridColors]) => {
    const img = new Image();
    img.src = `data:image/png;base64,${b64}`;
    await img.decode();
    const c = Object.assign(document.createElement("canvas"), { width: img.width, height: img.height });
    const ctx = c.getContext("2d");
    ctx.drawImage(img, 0, 0);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    const hist = new Map();
    for (let i = 0; i < d.length; i += 4) { const k = (d[i] << 16) | (d[i + 1] << 8) | d[i + 2]; hist.set(k, (hist.get(k) ?? 0) + 1); }
    const bgKey = [...hist].sort((a, b) => b[1] - a[1])[0][0];
    const bg = [bgKey >> 16, (bgKey >> 8) & 255, bgKey & 255];
    const grids = gridColors.map((h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16)));
    const distToSegment = (p, a, b) => { // distance of colour p from the blends a..b
      const ab = b.map((v, i) => v - a[i]), ap = p.map((v, i) => v - a[i]);
      const len2 = ab.reduce((s, v) => s + v * v, 0) || 1;
      const t = Math.max(0, Math.min(1, ap.reduce((s, v, i) => s + v * ab[i], 0) / len2));
      return Math.hypot(...p.map((v, i) => v - (a[i] + t * ab[i])));
    };
    let dataPixels = 0;
    for (const [k, n] of hist) {
      const p = [k >> 16, (k >> 8) & 255, k & 255];
      if ([bg, ...grids].every((g) => distToSegment(p, bg, g) > 60)) dataPixels += n;
    }
    return { width: c.width, height: c.height, background: `rgb(${bg})`, data_pixels: dataPixels, data_fraction: dataPixels / (c.width * c.height) };
  }, [png.toString("base64"), gridColors]);
}

/** Turns what the DOM shows into pass/fail, panel by panel (generic over the layout's configById). */
function judge(seen) {
  const failures = [];
  let waitable = 0; // failures that more loading time may cure (the others are layout/recording mismatches)
  const push = (f, isStatic = false) => { failures.push(f); waitable += isStatic ? 0 : 1; };
  const year = args["expect-year"];
  if (!seen.startIso) push(`start time not shown (Data source sidebar shows ${JSON.stringify(seen.startText ?? null)})`);
  else {
    if (!seen.startIso.startsWith(year)) push(`start time ${seen.startIso} is not in ${year}`);
    if (rec.startNs !== undefined && seen.startIso !== nsToIso(rec.startNs)) push(`start time ${seen.startIso} != recording's first message ${nsToIso(rec.startNs)}`);
  }
  if (seen.endIso && rec.endNs !== undefined && seen.endIso !== nsToIso(rec.endNs)) push(`end time ${seen.endIso} != recording's last message ${nsToIso(rec.endNs)}`);
  if (!seen.problemsTabSelected) push("could not open the Data source sidebar's Problems tab");
  for (const p of seen.problems) push(`Foxglove lists a problem: ${p}`);

  const count = (t) => rec.counts.get(t) ?? 0;
  if (panelIds.length === 0) push("the layout shows no panels", true);
  const panels = panelIds.map((id) => [id, layout.configById[id]]).map(([id, cfg]) => {
    const type = panelType(id), dom = seen.panels[id] ?? {};
    const r = { id, type, title: dom.title, has_data: false };
    let waitablePanel = false;
    const fail = (why, isStatic = false) => {
      r.problem = r.problem ? `${r.problem}; ${why}` : why;
      waitablePanel ||= !isStatic;
    };
    const needTopics = (topics) => { // topics the panel is configured to show must be recorded
      for (const t of topics) if (!rec.counts.has(t)) fail(`topic ${t} is not in the recording`, true);
      r.expected_messages = topics.reduce((s, t) => s + count(t), 0);
    };
    if (!dom.rendered) fail("panel not rendered");
    else if (dom.error_state) fail(`panel shows an error: ${dom.error_state}`);
    switch (type) {
      case "Plot": {
        const paths = (cfg.paths ?? []).filter((p) => p.enabled !== false);
        needTopics([...new Set(paths.map((p) => topicOf(p.value)))]);
        r.checked_by = "legend values: one per enabled series whose topic has messages";
        if (cfg.showLegend === false || cfg.showPlotValuesInLegend === false) fail("cannot check: the layout hides the legend or its values", true);
        r.legend = dom.legend;
        // Count rather than match rows: with a disabled path, Foxglove 1.48 shifts the values up a row.
        const need = paths.filter((p) => count(topicOf(p.value)) > 0).length;
        const have = (dom.legend ?? []).filter((l) => l.value).length;
        if (have < need) fail(`${have} of the ${need} recorded series show a value in the legend`);
        r.has_data = (dom.legend ?? []).some((l) => l.value);
        break;
      }
      case "map": {
        const fixes = [...rec.schemas].filter(([t, s]) => s === "foxglove.LocationFix" && !(cfg.disabledTopics ?? []).includes(t)).map(([t]) => t);
        r.expected_messages = fixes.reduce((s, t) => s + count(t), 0);
        r.checked_by = 'no "Waiting for first GPS point..." and the Leaflet map draws tracks/markers';
        r.shapes = dom.shapes;
        r.has_data = !!dom.leaflet && !dom.empty_state && dom.shapes > 0;
        break;
      }
      case "3D": {
        const topics = Object.entries(cfg.topics ?? {}).filter(([, v]) => v.visible !== false).map(([t]) => t).filter((t) => rec.counts.has(t));
        r.expected_messages = topics.reduce((s, t) => s + count(t), 0);
        if (topics.length === 0) fail("none of the panel's visible topics is in the recording", true);
        r.checked_by = "≥ 100 canvas pixels that are neither background nor grid (poses, frame axes, …)";
        r.pixels = seen.threeD[id];
        r.has_data = !!dom.canvas && (r.pixels?.data_pixels ?? 0) >= 100;
        break;
      }
      case "RosOut":
        needTopics([cfg.topicToRender ?? "/rosout"]);
        r.checked_by = "log rows in the panel's list";
        Object.assign(r, { rows: dom.rows, last_row: dom.last_row });
        r.has_data = dom.rows > 0;
        break;
      case "RawMessages":
        needTopics([topicOf(cfg.topicPath)].filter(Boolean));
        r.checked_by = "a message tree (or single value) instead of an empty state";
        r.tree_nodes = dom.tree_nodes;
        r.has_data = !dom.empty_state && (dom.tree_nodes > 0 || !!dom.single_value);
        break;
      case "Table":
        needTopics([topicOf(cfg.topicPath)].filter(Boolean));
        r.checked_by = "table body rows";
        r.rows = dom.rows;
        r.has_data = !dom.empty_state && dom.rows > 0;
        break;
      default:
        r.checked_by = "nothing: no check implemented for this panel type";
        fail(`no check for panel type ${type} (add one to check.mjs)`, true);
    }
    if (r.expected_messages === 0) r.note = "its topics have no messages in this recording: an empty panel is expected";
    else if (!r.has_data) fail(dom.empty_state ? `panel shows "${dom.empty_state}"` : "panel shows no data");
    if (r.problem) push(`panel ${id}: ${r.problem}`, !waitablePanel);
    return r;
  });
  return { ok: failures.length === 0, settled: waitable === 0, failures, panels };
}
