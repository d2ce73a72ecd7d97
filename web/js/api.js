// The daemon's JSON API (docs/protocol.md, section 9). Same origin; "?token=" of the page is
// passed on as a Bearer token. Never throws: returns {ok, status, data} or {ok: false, status,
// error} (status 0 when the daemon could not be reached).

const token = new URLSearchParams(location.search).get('token');

export async function getJson(path) {
  try {
    const res = await fetch(path, {
      headers: token ? { Authorization: `Bearer ${token}` } : {},
      cache: 'no-store',
    });
    let body = null;
    try {
      body = await res.json();
    } catch {
      body = null;
    }
    if (!res.ok) return { ok: false, status: res.status, error: body?.error ?? res.statusText };
    return { ok: true, status: res.status, data: body };
  } catch (e) {
    return { ok: false, status: 0, error: String(e) };
  }
}

export const api = {
  status: () => getJson('/api/status'),
  sessions: () => getJson('/api/sessions'),
  fits: (id) => getJson(`/api/sessions/${encodeURIComponent(id)}/fits`),
  samples: (id, fromMs, toMs) => {
    const q = new URLSearchParams();
    if (Number.isFinite(fromMs)) q.set('from', String(Math.floor(fromMs)));
    if (Number.isFinite(toMs)) q.set('to', String(Math.ceil(toMs)));
    const qs = q.toString();
    return getJson(`/api/sessions/${encodeURIComponent(id)}/samples${qs ? `?${qs}` : ''}`);
  },
  spectrum: () => getJson('/api/spectrum'),
};
