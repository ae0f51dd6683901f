# aplnav_study: the study interface for real participants (paper section 4.2): the SQLite store, the
# phases and questionnaires, the planner preview, the learning sessions of the interaction phase, the
# query images, the export, and the HTTP(S) server with its page (web/).
aplnav_library(aplnav_study
  SOURCES
    db.cc
    design.cc
    flow.cc
    export.cc
    planner_preview.cc
    learner.cc
    results.cc
    scenarios.cc
    query_renderer.cc
    api.cc
    server.cc
    teleop_service.cc
  DEPS aplnav_worlds aplnav_models aplnav_sim aplnav_planner aplnav_learning aplnav_render nlohmann_json::nlohmann_json PkgConfig::SQLITE3
       PkgConfig::HTTPLIB OpenSSL::SSL OpenSSL::Crypto)
