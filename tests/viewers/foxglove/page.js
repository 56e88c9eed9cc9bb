// Mounts Foxglove Studio (window.App from the studio-base bundle) with an in-memory layout store
// seeded with /layout.json under the id given by ?layoutId=, and the remote-file data source.
/* global React, ReactDOM, App, RemoteDataSourceFactory, McapLocalDataSourceFactory, initI18n */
(async () => {
  const layoutId = new URL(location.href).searchParams.get("layoutId") || "skyfleet";
  const data = await (await fetch("/layout.json")).json();
  const layouts = new Map(); // key: namespace + "/" + id
  const now = new Date().toISOString();
  layouts.set(`local/${layoutId}`, {
    id: layoutId, name: "skyfleet", permission: "CREATOR_WRITE",
    baseline: { data, savedAt: now }, working: undefined, syncInfo: undefined,
  });
  const layoutStorage = {
    list: async (ns) => [...layouts].filter(([k]) => k.startsWith(ns + "/")).map(([, l]) => l),
    get: async (ns, id) => layouts.get(`${ns}/${id}`),
    put: async (ns, layout) => (layouts.set(`${ns}/${layout.id}`, layout), layout),
    delete: async (ns, id) => void layouts.delete(`${ns}/${id}`),
    importLayouts: async () => {},
    migrateUnnamespacedLayouts: async () => {},
  };

  const config = new Map([
    ["timezone", "UTC"], ["colorScheme", "light"], ["telemetry.telemetryEnabled", false],
    ["telemetry.crashReportingEnabled", false], ["ui.open-dialog-startup", false],
    ["updates.enabled", false], ["hideSignInPrompt", true], ["launchPreference", "web"],
  ]);
  const listeners = new Map();
  const appConfiguration = {
    get: (k) => config.get(k),
    set: async (k, v) => { config.set(k, v); (listeners.get(k) ?? []).forEach((cb) => cb(v)); },
    addChangeListener: (k, cb) => listeners.set(k, [...(listeners.get(k) ?? []), cb]),
    removeChangeListener: (k, cb) => listeners.set(k, (listeners.get(k) ?? []).filter((x) => x !== cb)),
  };

  await initI18n();
  ReactDOM.render(
    React.createElement(App, {
      deepLinks: [location.href],
      dataSources: [new RemoteDataSourceFactory(), new McapLocalDataSourceFactory()],
      appConfiguration, layoutStorage, extensionLoaders: [], enableGlobalCss: true,
    }),
    document.getElementById("root"),
  );
  window.__skyfleetMounted = true;
})().catch((e) => { window.__skyfleetError = String(e?.stack ?? e); console.error(e); });
