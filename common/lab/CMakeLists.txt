# ives_lab: the DDS layer every lab service links (topics, QoS, the lockstep
# protocol, the shared service main). Stands on common/scenario.
find_package(Threads REQUIRED)
add_library(ives_lab STATIC ives_lab.c ives_lab_signals.c ives_lab_qos.c ives_lab_status.c ives_lab_samples.c ives_lab_table.c ives_lab_pin.c ives_lab_observers.c ives_lab_topics.c ives_pace.c ives_rt.c ives_rt_read.c ives_rt_barrier.c ives_rt_stats.c ives_rt_clock.c ives_service.c ives_exchange_rule.c ives_transport_dds.c ives_inproc.c)
target_include_directories(ives_lab PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ives_lab PUBLIC ives_topics ives_scenario Threads::Threads)
