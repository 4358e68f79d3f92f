# A Makefile consumer of the installed kernel through pkg-config.
# SPDX-License-Identifier: Apache-2.0
CFLAGS += -std=c11 -Wall -Wextra -Werror $(shell pkg-config --cflags ssm_kernel)
LDLIBS += $(shell pkg-config --libs ssm_kernel)
LDFLAGS += -Wl,-rpath,$(shell pkg-config --variable=libdir ssm_kernel)
consumer_pc: consumer.c
	$(CC) $(CFLAGS) -o $@ $< $(LDFLAGS) $(LDLIBS)
