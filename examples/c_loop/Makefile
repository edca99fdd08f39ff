# Builds the closed loop of main.c against the generated Buehler code: plain C99, math.h only.
#   make && ./c_loop
CC ?= gcc
CFLAGS ?= -std=c99 -O2 -Wall -Wextra -Werror -pedantic
GENERATED ?= ../../generated/buehler

c_loop: main.c $(GENERATED)/buehler.c $(GENERATED)/buehler.h
	$(CC) $(CFLAGS) -I$(GENERATED) -o $@ main.c $(GENERATED)/buehler.c -lm

clean:
	rm -f c_loop

.PHONY: clean
