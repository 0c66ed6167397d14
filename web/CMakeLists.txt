# The studio's browser UI (TypeScript, Vite) and its tests. `npm ci` installs the locked
# dependencies into web/node_modules when package-lock.json changes; the build writes
# ${CMAKE_CURRENT_BINARY_DIR}/dist, where `mvtf serve` looks by default (MVTF_WEB_DIST_DIR).
find_program(NPM_EXECUTABLE npm REQUIRED)
find_program(NODE_EXECUTABLE node REQUIRED)

set(web_src ${CMAKE_CURRENT_SOURCE_DIR})
set(web_dist ${CMAKE_CURRENT_BINARY_DIR}/dist)
file(GLOB web_sources CONFIGURE_DEPENDS ${web_src}/src/*.ts ${web_src}/src/*.css)

add_custom_command(
  OUTPUT ${web_src}/node_modules/.package-lock.json
  COMMAND ${NPM_EXECUTABLE} ci --no-audit --no-fund --loglevel=error
  WORKING_DIRECTORY ${web_src}
  DEPENDS ${web_src}/package.json ${web_src}/package-lock.json
  COMMENT "web: npm ci")
add_custom_command(
  OUTPUT ${web_dist}/index.html
  COMMAND ${CMAKE_COMMAND} -E env MVTF_WEB_OUT=${web_dist} ${NPM_EXECUTABLE} run build --silent
  WORKING_DIRECTORY ${web_src}
  DEPENDS ${web_src}/node_modules/.package-lock.json ${web_src}/index.html ${web_src}/vite.config.ts
          ${web_src}/tsconfig.json ${web_sources}
  COMMENT "web: vite build -> ${web_dist}")
add_custom_target(mvtf_web ALL DEPENDS ${web_dist}/index.html)

if(MVTF_BUILD_TESTS)
  add_test(NAME web_unit COMMAND ${NPM_EXECUTABLE} test --silent WORKING_DIRECTORY ${web_src})
  set_tests_properties(web_unit PROPERTIES TIMEOUT 120)
  # End-to-end: synth tumor -> mvtf serve -> Debian's chromium through playwright-core.
  # Screenshots of every step land in e2e-artifacts/.
  add_test(NAME web_e2e
    COMMAND ${NODE_EXECUTABLE} ${web_src}/e2e/studio.e2e.mjs
            --mvtf $<TARGET_FILE:mvtf_cli> --web ${web_dist} --out ${CMAKE_CURRENT_BINARY_DIR}/e2e-artifacts
    WORKING_DIRECTORY ${web_src})
  set_tests_properties(web_e2e PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
  # Issue 9's seismic use cases (sample lasso -> KDE HDTF / Gaussian TFs -> seed -> Dice).
  add_test(NAME web_e2e_hdtf
    COMMAND ${NODE_EXECUTABLE} ${web_src}/e2e/hdtf.e2e.mjs
            --mvtf $<TARGET_FILE:mvtf_cli> --web ${web_dist} --out ${CMAKE_CURRENT_BINARY_DIR}/e2e-hdtf-artifacts
    WORKING_DIRECTORY ${web_src})
  set_tests_properties(web_e2e_hdtf PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
  # The combined 2D+1D editor on synth shells: derived attributes from the UI, a CombinedTF
  # built with the mouse, Dice >= 0.8 for the three inner spheres (screenshots in
  # e2e-combined/).
  add_test(NAME web_e2e_combined
    COMMAND ${NODE_EXECUTABLE} ${web_src}/e2e/combined.e2e.mjs
            --mvtf $<TARGET_FILE:mvtf_cli> --web ${web_dist} --out ${CMAKE_CURRENT_BINARY_DIR}/e2e-combined
    WORKING_DIRECTORY ${web_src})
  set_tests_properties(web_e2e_combined PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
  # Medical display conventions on two NIfTI phantoms with a marker in one corner: superior
  # up, the patient's left on the right, letters at the edges (screenshots in e2e-orientation/).
  add_test(NAME web_e2e_orientation
    COMMAND ${NODE_EXECUTABLE} ${web_src}/e2e/orientation.e2e.mjs
            --mvtf $<TARGET_FILE:mvtf_cli> --web ${web_dist} --out ${CMAKE_CURRENT_BINARY_DIR}/e2e-orientation
    WORKING_DIRECTORY ${web_src})
  set_tests_properties(web_e2e_orientation PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
endif()
