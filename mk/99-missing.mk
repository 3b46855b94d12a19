# Targets whose part is not built yet say so and fail; nothing fakes success.
define not-built
	@echo "make $@: $(1) is not built yet" >&2; exit 1
endef

ifndef HAVE_HOST
.PHONY: host
host: ## build build/host/robutt-sim
	$(call not-built,host_sim)
endif
ifndef HAVE_FIRMWARE
.PHONY: firmware
firmware: ## build the Cortex-M image build/firmware/robutt.elf
	$(call not-built,the Cortex-M port)
endif
ifndef HAVE_DEMO
.PHONY: demo
demo: ## the main job: simulate the paper's target + 50 obstacles run
	$(call not-built,the demo)
endif
