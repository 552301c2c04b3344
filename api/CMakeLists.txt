# The public schema's seam (hevsize_api): proto <-> engine conversion and the
# proto3 JSON text form. Used by the server, the client and hevsize-engine;
# links no server code.
add_library(hevsize_api STATIC convert.cc convert_pareto.cc convert_wear.cc display.cc proto_json.cc evaluator_convert.cc evaluation_table.cc)
target_link_libraries(hevsize_api PUBLIC hevsize_engine hevsize_report hevsize_proto)
