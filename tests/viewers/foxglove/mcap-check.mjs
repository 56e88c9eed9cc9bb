#!/usr/bin/env node
// Reads each MCAP file with @mcap/core's McapIndexedReader (the reader Foxglove uses) and checks
// its index and summary against the messages actually read. One JSON line per file; exit 1 if any fails.
//   node tests/viewers/foxglove/mcap-check.mjs FILE.mcap...
import { open } from "node:fs/promises";
import { requireDep } from "./deps.mjs";

const { McapIndexedReader } = requireDep("@mcap/core");
const { FileHandleReadable } = requireDep("@mcap/nodejs");
const { loadDecompressHandlers } = requireDep("@mcap/support");

async function check(file, decompressHandlers) {
  const problems = [];
  const fh = await open(file, "r");
  try {
    const reader = await McapIndexedReader.Initialize({ readable: new FileHandleReadable(fh), decompressHandlers });
    reader.chunkIndexes.forEach((ci, i) => {
      const at = `chunk ${i} (offset ${ci.chunkStartOffset})`;
      if (ci.messageIndexLength === 0n || ci.messageIndexOffsets.size === 0)
        problems.push(`${at}: no message index (messageIndexLength ${ci.messageIndexLength}, ${ci.messageIndexOffsets.size} offsets)`);
      if (ci.messageStartTime === 0n) problems.push(`${at}: messageStartTime is 0`);
      if (ci.messageEndTime < ci.messageStartTime) problems.push(`${at}: messageEndTime < messageStartTime`);
    });
    const counts = new Map();
    let n = 0n, min, max, zeroLogTime = 0;
    for await (const m of reader.readMessages({ validateCrcs: true })) {
      n++;
      counts.set(m.channelId, (counts.get(m.channelId) ?? 0n) + 1n);
      if (m.logTime === 0n) zeroLogTime++;
      if (min === undefined || m.logTime < min) min = m.logTime;
      if (max === undefined || m.logTime > max) max = m.logTime;
    }
    if (zeroLogTime > 0) problems.push(`${zeroLogTime} messages with logTime 0`);
    const st = reader.statistics;
    if (!st) problems.push("no Statistics record in the summary");
    else {
      if (st.messageCount !== n) problems.push(`statistics.messageCount ${st.messageCount} != ${n} messages read`);
      for (const id of new Set([...st.channelMessageCounts.keys(), ...counts.keys()])) {
        const want = st.channelMessageCounts.get(id) ?? 0n, got = counts.get(id) ?? 0n;
        if (want !== got) problems.push(`channel ${id} (${reader.channelsById.get(id)?.topic}): statistics say ${want}, read ${got}`);
      }
      if (n > 0n && st.messageStartTime !== min) problems.push(`statistics.messageStartTime ${st.messageStartTime} != min logTime ${min}`);
      if (n > 0n && st.messageEndTime !== max) problems.push(`statistics.messageEndTime ${st.messageEndTime} != max logTime ${max}`);
    }
    return {
      file, ok: problems.length === 0, problems,
      messages: Number(n), chunks: reader.chunkIndexes.length, channels: reader.channelsById.size,
      start_time: min === undefined ? null : nsToIso(min), end_time: max === undefined ? null : nsToIso(max),
    };
  } finally {
    await fh.close();
  }
}

const nsToIso = (ns) => new Date(Number(ns / 1000000n)).toISOString();

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error("usage: mcap-check.mjs FILE.mcap...");
  process.exit(2);
}
const decompressHandlers = await loadDecompressHandlers();
let allOk = true;
for (const file of files) {
  let result;
  try {
    result = await check(file, decompressHandlers);
  } catch (e) {
    result = { file, ok: false, problems: [`read failed: ${e?.message ?? e}`] };
  }
  allOk &&= result.ok;
  console.log(JSON.stringify(result));
}
process.exit(allOk ? 0 : 1);
