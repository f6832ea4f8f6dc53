// Host page for npm's prebuilt @foxglove/studio-base bundle (Foxglove Studio 1.48, UMD, its
// exports on `self`): renders its App with the MCAP data sources, in-memory app settings and
// a layout store holding ./layout.json (id "uavsim"), selected at start. The data source comes
// from the URL (?ds=remote-file&ds.url=...&time=...), as in Foxglove's web app.
(async function () {
  const h = React.createElement;
  const S = self;
  class MemoryConfig {
    constructor(values) { this.values = new Map(Object.entries(values)); this.listeners = new Map(); }
    get(key) { return this.values.get(key); }
    async set(key, value) { this.values.set(key, value); (this.listeners.get(key) || []).forEach((cb) => cb(value)); }
    addChangeListener(key, cb) { this.listeners.set(key, [...(this.listeners.get(key) || []), cb]); }
    removeChangeListener(key, cb) { this.listeners.set(key, (this.listeners.get(key) || []).filter((x) => x !== cb)); }
  }
  class MemoryLayouts {
    constructor() { this.namespaces = new Map(); }
    ns(name) { if (!this.namespaces.has(name)) this.namespaces.set(name, new Map()); return this.namespaces.get(name); }
    async list(name) { return [...this.ns(name).values()]; }
    async get(name, id) { return this.ns(name).get(id); }
    async put(name, layout) { this.ns(name).set(layout.id, layout); return layout; }
    async delete(name, id) { this.ns(name).delete(id); }
    async migrateUnnamespacedLayouts() {}
    async importLayouts({ fromNamespace, toNamespace }) {
      for (const l of await this.list(fromNamespace)) await this.put(toNamespace, l);
    }
  }
  S.installDevtoolsFormatters(); S.overwriteFetch();
  await S.waitForFonts(); await S.initI18n();
  const layouts = new MemoryLayouts();
  const data = await (await fetch("layout.json")).json();
  // The migration the app applies to stored layouts (a layout file is LayoutData).
  await layouts.put("local", S.migrateLayout({ id: "uavsim", name: "uavsim (tools/foxglove-layout.json)",
    permission: "CREATOR_WRITE", data }));
  localStorage.setItem("studio.profile-data", JSON.stringify({ currentLayoutId: "uavsim" }));
  const appConfiguration = new MemoryConfig({ timezone: "UTC", "time.format": "SEC",
    "telemetry.telemetryEnabled": false, "telemetry.crashReportingEnabled": false,
    hideSignInPrompt: true, launchPreference: "web", "ui.open-dialog-startup": false });
  ReactDOM.render(h(S.App, {
    enableLaunchPreferenceScreen: false, deepLinks: [window.location.href],
    dataSources: [new S.McapLocalDataSourceFactory(), new S.RemoteDataSourceFactory()],
    appConfiguration, layoutStorage: layouts, extensionLoaders: [], enableGlobalCss: true,
  }), document.getElementById("root"));
})().catch((e) => {
  console.error("host failed", e);
  document.body.insertAdjacentText("afterbegin", "host failed: " + e);
});
