# What `cmake --install` puts under a prefix, and the Debian package of the same files (`cpack -G DEB`).
# The libraries are static and linked into aplnav: the prefix gets bin/aplnav and its data,
#   share/aplnav/worlds/{facility,tiny}/  the embedded worlds (world.yaml, map.yaml, map.pgm, layout.yaml,
#                                         rules.yaml or rules/*.yaml)
#   share/aplnav/models/diffdrive/        the robot (package.xml, urdf/, meshes/)
#   share/aplnav/study/web/               the study page (index.html, app.js, style.css) and the experimenter's (admin.html, admin.js)
# which worlds/data_dir.cc finds at run time from the executable's folder. Tests and benchmarks are not
# installed.

# installing (cmake --install, make install, cpack) takes what the build holds and starts no build of every
# target: the install tests package the build while other tests run, and a test that fails to compile
# must not stop the package of aplnav. Build aplnav first.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)

install(TARGETS aplnav RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# studies and comparisons as Slurm job arrays: the submit script, its sbatch templates beside the data
# (it looks for them in ../share/aplnav/slurm next to itself)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/slurm/aplnav-slurm DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/scripts/slurm/shard.sbatch.in ${PROJECT_SOURCE_DIR}/scripts/slurm/merge.sbatch.in
  DESTINATION ${APLNAV_INSTALL_DATADIR}/slurm)

# data folders by the kinds of files they hold, so that a new rule set or mesh is installed without a
# change here while editor and output files left in the tree are not
install(DIRECTORY ${PROJECT_SOURCE_DIR}/worlds/facility ${PROJECT_SOURCE_DIR}/worlds/tiny
  DESTINATION ${APLNAV_INSTALL_DATADIR}/worlds
  FILES_MATCHING PATTERN "*.yaml" PATTERN "*.pgm" PATTERN "*.png")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/models/diffdrive
  DESTINATION ${APLNAV_INSTALL_DATADIR}/models
  FILES_MATCHING PATTERN "package.xml" PATTERN "*.urdf" PATTERN "*.obj" PATTERN "*.stl" PATTERN "*.dae"
                 PATTERN "*.png")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/study/web
  DESTINATION ${APLNAV_INSTALL_DATADIR}/study
  FILES_MATCHING PATTERN "*.html" PATTERN "*.js" PATTERN "*.css")

# the Debian package: the same files under /usr, its library dependencies found by dpkg-shlibdeps
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME aplnav)
set(CPACK_PACKAGE_VENDOR aplnav)
set(CPACK_PACKAGE_CONTACT "aplnav developers <aplnav@localhost>")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${CPACK_PACKAGE_CONTACT}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "testbed for studies of robot traffic rules revised by active preference learning")
string(CONCAT CPACK_PACKAGE_DESCRIPTION
  "A participant draws traffic rules for a mobile robot on the map of an\n"
  "industrial facility; aplnav revises them by active preference learning,\n"
  "shows path comparisons rendered offscreen, and drives the paths with a\n"
  "differential-drive robot in MuJoCo. It includes the synthetic study with\n"
  "simulated participants and the study interface for real participants\n"
  "(aplnav serve).")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# programs aplnav runs: ffmpeg for the video of render run (unless --no-mp4), gnuplot for the study's
# plots when present
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "ffmpeg")
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "gnuplot-nox")
set(CPACK_STRIP_FILES ON)
include(CPack)
