import { defineConfig } from 'vite';

// The build goes wherever MVTF_WEB_OUT says (web/CMakeLists.txt: the build tree), else dist/.
export default defineConfig({
  base: './',
  build: { outDir: process.env.MVTF_WEB_OUT ?? 'dist', emptyOutDir: true, target: 'es2020' },
  test: { include: ['tests/**/*.test.ts'], environment: 'node' },
});
