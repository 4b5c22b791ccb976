# Build the embedding examples from the generated C source alone (no CasADi needed).
GENERATED ?= ../../generated/c
CC ?= cc
CFLAGS ?= -O3 -std=c99 -Wall

all: embed jacobian

embed: main.c $(GENERATED)/stickslip_model.c $(GENERATED)/stickslip_model.h
	$(CC) $(CFLAGS) -I$(GENERATED) main.c $(GENERATED)/stickslip_model.c -o $@ -lm

jacobian: jacobian.c $(GENERATED)/stickslip_model.c $(GENERATED)/stickslip_model.h
	$(CC) $(CFLAGS) -I$(GENERATED) jacobian.c $(GENERATED)/stickslip_model.c -o $@ -lm

clean:
	rm -f embed jacobian

.PHONY: all clean
