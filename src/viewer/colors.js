// Colours shared by the 3-D view and the legend, as sRGB bytes.

export const BACKGROUND = [0x1d, 0x21, 0x27];
export const NEUTRAL_JOINT = [0x5a, 0xa9, 0xff];
export const ORIGINAL_JOINT = [0xe4, 0xe4, 0xf0];
export const DECODED_BONE = [0xc9, 0xcd, 0xd4];
export const ORIGINAL_BONE = [0x9c, 0x9c, 0xb4];

const STOPS = [[0x22, 0xc5, 0x5e], [0xfa, 0xcc, 0x15], [0xef, 0x44, 0x44]];

// Green at 0 cm, yellow at half the tolerance, red at the tolerance and beyond.
export function errorColor(errorCm, toleranceCm) {
  const s = Math.min(Math.max(errorCm / toleranceCm, 0), 1) * (STOPS.length - 1);
  const i = Math.min(Math.floor(s), STOPS.length - 2), f = s - i;
  return STOPS[i].map((c, q) => Math.round(c + (STOPS[i + 1][q] - c) * f));
}

export const css = (rgb) => `rgb(${rgb.join(',')})`;

// CSS gradient for the legend bar, sampled from errorColor itself.
export function legendGradient() {
  const stops = [];
  for (let i = 0; i <= 10; ++i) stops.push(`${css(errorColor(i / 10, 1))} ${i * 10}%`);
  return `linear-gradient(to right, ${stops.join(', ')})`;
}
