// The console page: status and dictionary, then Open MCT with the hilstation plugin and views.
import { getJson, SampleStream } from './console-api.js';
import { anchorSessionTime } from './session-time.js';
import { HilstationPlugin, NS } from './telemetry-plugin.js';
import { consoleObjects } from './layouts.js';
import { attitudeViewProvider } from './attitude-view.js';
import { tableViewProvider } from './safe-table-view.js';
import { eventListViewProvider } from './event-list-view.js';
import { startStatusBar } from './status-bar.js';

const openmct = window.openmct;

async function waitForStatus(message) {
  for (;;) {
    try {
      return await getJson('/api/status');
    } catch (e) {
      message.textContent = `waiting for the console (${e.message}) …`;
      await new Promise((resolve) => setTimeout(resolve, 1000));
    }
  }
}

async function start() {
  const message = document.getElementById('hs-loading');
  const status = await waitForStatus(message);
  anchorSessionTime(status);
  const dictionary = await getJson('/api/dictionary');
  const stream = new SampleStream(dictionary);
  startStatusBar(document.getElementById('hs-bar'), stream, status);

  // The realtime window holds the whole session up to 5 minutes (a 60 s session at full width).
  const windowMs = Math.min(Math.max(status.duration_s || 60, 30), 300) * 1000 + 5000;
  const clockOffsets = { start: -windowMs, end: 2000 };
  openmct.setAssetPath('node_modules/openmct/dist');
  openmct.install(openmct.plugins.Espresso());
  openmct.install(openmct.plugins.UTCTimeSystem());
  openmct.install(
    openmct.plugins.Conductor({
      menuOptions: [
        { name: 'Realtime', timeSystem: 'utc', clock: 'local', clockOffsets },
        { name: 'Fixed', timeSystem: 'utc', bounds: { start: Date.now() - status.t_s * 1000, end: Date.now() } },
      ],
    }),
  );
  const { objects, folders } = consoleObjects(dictionary);
  openmct.install(HilstationPlugin({ dictionary, stream, objects, folders }));
  const views = [['hilstation.attitude', 'Attitude 3-D view'], ['hilstation.table', 'SAFE table view'],
    ['hilstation.events', 'Event list']];
  for (const [type, name] of views) {
    openmct.types.addType(type, { name, cssClass: 'icon-object', creatable: false });
  }
  openmct.objectViews.addProvider(attitudeViewProvider(stream, status));
  openmct.objectViews.addProvider(tableViewProvider(stream, status));
  openmct.objectViews.addProvider(eventListViewProvider(stream));

  if (!window.location.hash.startsWith('#/browse/')) {
    window.location.hash = `#/browse/${NS}:root/${NS}:layout?hideTree=true&hideInspector=true`;
  }
  message.remove();
  openmct.start(document.getElementById('hs-openmct'));
  openmct.time.setClock('local');
  openmct.time.setClockOffsets(clockOffsets);
}

start();
