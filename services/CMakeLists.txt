# The models (services/<x>/<x>_model.c, on common/ only), the lab services
# (services/<x>/main.c), the reference runner (sim/) and the offline
# synthesis (synth/).
add_subdirectory(road)
add_subdirectory(srm)
add_subdirectory(tire)
add_subdirectory(controller)
add_subdirectory(plant)
add_subdirectory(sim)
add_subdirectory(synth)
add_subdirectory(recorder)
add_subdirectory(container)
