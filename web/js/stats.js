// Statistics of a window of 1 Hz speeds, as in Table 1 of the paper.

// Population statistics (sigma uses 1/N, like Eq. 4 of the paper). Empty input: count 0 and
// null for every other field.
export function sampleStats(speed) {
  const n = speed.length;
  if (!n) return { count: 0, mean: null, sigma: null, min: null, max: null };
  let sum = 0, min = Infinity, max = -Infinity;
  for (const v of speed) {
    sum += v;
    min = Math.min(min, v);
    max = Math.max(max, v);
  }
  const mean = sum / n;
  let ss = 0;
  for (const v of speed) ss += (v - mean) ** 2;
  return { count: n, mean, sigma: Math.sqrt(ss / n), min, max };
}
