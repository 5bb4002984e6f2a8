/// <reference types="vite/client" />
declare module '@wasm/hooke_wasm.mjs' {
  const createHooke: (opts?: { locateFile?: (path: string) => string }) => Promise<unknown>;
  export default createHooke;
}
declare module '@wasm/hooke_wasm.wasm?url' {
  const url: string;
  export default url;
}
